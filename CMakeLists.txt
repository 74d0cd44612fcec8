cmake_minimum_required(VERSION 3.22)
project(trimo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warnings as errors is for the project's own builds (scripts/build.sh and
# CI turn it on); a plain `cmake` of any build type must build.
option(TRIMO_WERROR "Treat compiler warnings as errors" OFF)
option(TRIMO_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRIMO_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(TRIMO_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(TRIMO_BUILD_UNIT_TESTS "With the tests: build the unit tests too (off: the end-to-end tests only)" ON)
option(TRIMO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The evaluations (src/trimo/eval, `trimo eval`) are offline accuracy tables over the
# simulator; the sanitizer build leaves them out (scripts/build.sh
# --sanitize), as it leaves out the benchmarks.
option(TRIMO_BUILD_EVALS "Build the accuracy evaluations and trimo eval" ON)

find_program(TRIMO_CCACHE ccache)
if(TRIMO_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TRIMO_CCACHE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)

if(TRIMO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(TRIMO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where the project's data files live; the executable and tests look here
# unless TRIMO_DATA_DIR is set in the environment.
set(TRIMO_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH "trimo data directory")

# Eigen checks for heap allocation where a test forbids it (the fused
# real-time path must not allocate); one setting for every target keeps
# Eigen's inline functions identical everywhere.
add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)

include(cmake/trimo_helpers.cmake)

add_subdirectory(src/trimo)
if(TRIMO_BUILD_BENCHMARKS)
  add_subdirectory(benchmark)
endif()

# Installation: the executable, the data it ships, the viewer's page with
# three.js, and the documentation. The installed trimo finds data/ and
# web/ at ../share/trimo beside its bin/ (util/data_dir.h).
include(GNUInstallDirs)
install(TARGETS trimo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/data)
install(FILES web/index.html web/viewer.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/web)
# three.js comes from npm (scripts/install-deps.sh); without it the viewer
# page is installed without its 3D view.
set(TRIMO_THREE_DIR ${PROJECT_SOURCE_DIR}/web/node_modules/three)
install(FILES ${TRIMO_THREE_DIR}/build/three.module.js
              ${TRIMO_THREE_DIR}/build/three.core.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/web/node_modules/three/build
        OPTIONAL)
install(FILES ${TRIMO_THREE_DIR}/examples/jsm/controls/OrbitControls.js
        DESTINATION
          ${CMAKE_INSTALL_DATADIR}/trimo/web/node_modules/three/examples/jsm/controls
        OPTIONAL)
install(FILES ${TRIMO_THREE_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/web/node_modules/three
        OPTIONAL)
# uPlot, from npm too: `trimo report` inlines it into its pages.
set(TRIMO_UPLOT_DIR ${PROJECT_SOURCE_DIR}/web/node_modules/uplot)
install(FILES ${TRIMO_UPLOT_DIR}/dist/uPlot.iife.min.js
              ${TRIMO_UPLOT_DIR}/dist/uPlot.min.css
        DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/web/node_modules/uplot/dist
        OPTIONAL)
install(FILES ${TRIMO_UPLOT_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DATADIR}/trimo/web/node_modules/uplot
        OPTIONAL)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package: `cpack -G DEB` in the build folder. Its dependencies
# are the Debian packages of the shared libraries trimo links, found by
# dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME trimo)
set(CPACK_PACKAGE_VENDOR "trimo")
set(CPACK_PACKAGE_CONTACT "trimo developers <trimo@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Self-calibrating real-time markerless motion capture from several depth sensors")
set(CPACK_PACKAGE_INSTALL_DIRECTORY trimo)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)


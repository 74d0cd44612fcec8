# Layers, lowest first; each library depends only on the ones above it here
# (checked by trimo_layering_test below).
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(skeleton)
add_subdirectory(fusion)
add_subdirectory(kinematics)
add_subdirectory(calib)
add_subdirectory(sync)
add_subdirectory(protocol)
add_subdirectory(pipeline)
add_subdirectory(formats)
add_subdirectory(sim)
add_subdirectory(report)
add_subdirectory(net)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(viz)
# The evaluations (`trimo eval`) are offline accuracy tables over the
# simulator; the sanitizer build leaves them out (scripts/build.sh
# --sanitize), as it leaves out the benchmarks.
if(TRIMO_BUILD_EVALS)
  add_subdirectory(eval)
endif()
add_subdirectory(exe)

# The layers above, checked from the sources (each library's links and
# includes); the check first shows that it finds a breach it is given.
if(TRIMO_BUILD_TESTS)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME trimo_layering_test
    COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_layers.py
            --self-test ${CMAKE_CURRENT_SOURCE_DIR})
  # What lets CI skip a file clang-tidy found clean (scripts/tidy.sh): its
  # key changes with every input of the file's findings.
  add_test(NAME trimo_tidy_cache_test
    COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/tidy_cache.py
            --self-test)
endif()

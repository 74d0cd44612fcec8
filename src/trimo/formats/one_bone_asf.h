#pragma once

namespace trimo::testing {

// An ASF skeleton of one bone with two rotations (rx, rz), for the tests
// and the fuzzer of the AMC reader, which need a skeleton to move.
inline constexpr const char* kOneBoneAsf = R"(:version 1.10
:units
  length 1
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name up
     direction 0 1 0
     length 2
     axis 0 0 0 XYZ
    dof rx rz
  end
:hierarchy
  begin
    root up
  end
)";

}  // namespace trimo::testing

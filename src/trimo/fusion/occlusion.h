#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "trimo/geometry/camera.h"
#include "trimo/skeleton/body_frame.h"

namespace trimo {

// The thesis's occlusion compensation (section 3.6).

// Eq. 3.32: segments p1-p2 and q1-q2 of the image plane cross (bounding
// boxes overlap and each segment's ends lie strictly on both sides of the
// other's line).
bool SegmentsCross(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                   const Eigen::Vector2d& q1, const Eigen::Vector2d& q2);

// How many times each joint of one sensor's body is occluded in that
// sensor's view ("Shade"): for every pair of bones that cross in the image
// projection and share no joint, the bone farther from the sensor at the
// crossing has both its joints' counts raised. A joint the tracker reports
// as Inferred counts once more; a NotTracked joint gets a large count.
JointArray<int> OcclusionCounts(const Body& body_in_sensor,
                                const PinholeCamera& camera);

// Algorithm 8, as the thesis intends it: sort a joint's views by their
// occlusion count; keep every view with count 0, but at least floor(n/2)
// views (and at least 1), the least occluded first. Returns the indices
// (into `shade`) of the views kept, least occluded first.
std::vector<int> SelectViewsByOcclusion(std::span<const int> shade);

}  // namespace trimo

#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "trimo/fusion/body_fusion.h"
#include "trimo/fusion/fuser.h"

namespace trimo {

// Minimum-cost assignment of rows to columns (Hungarian algorithm, O(n^3)).
// Pairs whose cost exceeds `max_cost` are left unassigned. Returns, per
// row, its column or -1.
std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost, double max_cost);

// One person as fused at one instant, with an id that stays the same while
// they stay in view.
struct FusedPerson {
  uint64_t id = 0;
  FusedBody body;
  int sensors = 0;            // how many sensors saw them
  std::vector<size_t> views;  // indices into Update's `bodies`
  // The sensors of those views, in id order (the pipeline fills it in).
  std::vector<uint32_t> view_sensors;
  // How sure the left/right labelling is, 0.5 (nothing tells) to 1, and
  // how often it has been turned for this person.
  double side_confidence = 0.5;
  int side_switches = 0;
};

// Several people seen by several sensors. Each sensor's bodies are
// associated with the people being followed by the world distance of their
// pelvis to each person's last pelvis, carried on at its velocity over a
// gap (an assignment per sensor, gated;
// keeping a sensor's own tracking id on the same person is favoured);
// bodies left over, matched across sensors by distance, start new people.
// A person not seen for `forget_after_s` is dropped.
//
// Left and right: each view is labelled to agree with the person's last
// pose, which keeps the labelling from frame to frame but cannot tell it
// from its mirror. That is a hypothesis, kept with its evidence
// (SideEvidence: feet, knees, elbows, direction of travel), summed with a decay
// over `side_time_constant_s`; once the sum says the mirror by more than
// `side_switch_evidence`, the labelling is turned. A tie never turns it.
//
// Not thread-safe; the server's fusion loop owns one.
class PeopleTracker {
 public:
  struct Options {
    FusionOptions fusion;
    double gate_m = 0.6;  // farther than this: not the same person
    // Out of every view for up to this long, a person keeps their id: a
    // body is compared with where the person's last pelvis velocity has
    // taken them since, and the gate widens by gap_gate_mps for every
    // second of the gap (they may have turned or stopped).
    double forget_after_s = 2.5;
    double gap_gate_mps = 0.5;
    // Two people whose pelvises are this close are one: a body that
    // missed its person for a frame (a glitch, a wrong label) starts a
    // track on top of them, which would otherwise take part of their
    // views from then on. The newer track is dropped. (Two real people's
    // pelvises stay some 0.3 m apart; simulated people may walk through
    // each other, so this is kept below that.)
    double merge_m = 0.15;
    double same_id_bonus_m =
        0.2;  // a body keeping its tracking id counts as closer
    double side_time_constant_s = 2.0;
    // About half a second of a walker's contrary evidence from an unsure
    // start; several seconds of it against a well-founded labelling.
    double side_switch_evidence = 10.0;
    // A tracker's skeleton is shifted as a whole by centimetres, in each
    // view differently (docs/simulator.md). Where a view's shift differs
    // from the others' is learned against the fused body (the view's trunk
    // less the fused one: SpineBase, SpineMid, SpineShoulder and the hips,
    // each Tracked and within 15 cm; a running mean over this time
    // constant) and taken off, so that a joint fused from some of the views
    // lies where one fused from all of them would: the hips' line, say,
    // when a side view reports the far hip Inferred. The views' mean shift
    // stays: nothing in body frames tells it from the person standing
    // elsewhere. Learning each joint's own error instead did worse
    // (docs/accuracy.md). 0: the views as reported.
    double view_shift_time_constant_s = 1.0;

    // OK, or an error naming the first option out of its range (the
    // fusion's included).
    Status Check() const;
  };
  PeopleTracker() = default;
  explicit PeopleTracker(Options options) : options_(options) {}

  // All bodies every sensor reported at (about) time `t_s`: one BodyView
  // per body, any number per sensor.
  std::vector<FusedPerson> Update(double t_s, std::span<const BodyView> bodies);

 private:
  struct Track {
    uint64_t id = 0;
    JointPositions pose{};
    double last_seen_s = 0;
    std::map<uint32_t, uint64_t> tracking_ids;  // sensor -> its tracking id
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // pelvis, m/s
    double side_evidence = 0;  // for the labelling as it is
    int side_switches = 0;
    // Per sensor: its view's learned shift (world) and how many frames
    // went into it.
    struct ViewShift {
      Eigen::Vector3d shift = Eigen::Vector3d::Zero();
      int frames = 0;
    };
    std::map<uint32_t, ViewShift> view_shifts;
  };
  // Sets each view's world_shift from the track's learned shifts, then,
  // once fused, learns them from the fused body.
  void ApplyViewShifts(const Track& track, std::span<BodyView> views) const;
  void LearnViewShifts(std::span<const BodyView> views, const FusedBody& body,
                       double dt_s, Track* track) const;
  Options options_;
  std::vector<Track> tracks_;
  uint64_t next_id_ = 1;
};

}  // namespace trimo

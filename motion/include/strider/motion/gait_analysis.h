#pragma once
// Gait analysis: what a biomechanics reviewer measures of a walk from its joints' world positions,
// the feet's contact points (foot.h) and the feet's contacts, and how it compares with a normative
// gait. A generated Walk reports its contacts with its frames (analyse_walk); recorded motion, a
// motion capture say, has poses only, and its contacts are derived from the contact points' heights
// and speeds (analyse_motion, by the rule below). Both are then measured the same way.
//
// Here, unlike the rest of the library, angles are in degrees, as gait tables give them. Phases are
// fractions of the gait cycle from a foot's heel strike; lengths are fractions of the body height.
// Joint angles are sagittal and measured from the rest pose:
//   hip flexion: the thigh (hip to knee) forward of the pelvis's down axis, in the sagittal plane;
//   knee flexion: the angle between thigh and shank;
//   ankle dorsiflexion: the shank's forward lean plus the foot's toes-up pitch (heel to ball), in
//   the sagittal plane.
// The sagittal plane holds the vertical and the walking direction (from one left heel strike to
// the next).

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "strider/motion/pose.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"
#include "strider/motion/walk.h"

namespace strider::motion {

// One gait cycle of a normative gait, from the right heel strike, at evenly spaced phases.
struct NormativeGait {
  std::vector<double> phase;  // from 0 to 1
  std::vector<double> hip_flexion;         // degrees, right leg
  std::vector<double> knee_flexion;        // degrees, flexion positive
  std::vector<double> ankle_dorsiflexion;  // degrees
};

// Reads an OpenSim motion (.mot) of one gait cycle: tab-separated columns after "endheader", among
// them time, hip_flexion_r, knee_angle_r (flexion negative) and ankle_angle_r, in degrees. Times are
// taken as the cycle's phases once scaled to [0, 1].
Result<NormativeGait, std::string> read_opensim_motion(std::string_view text);
// OpenSim's normal_gait (models/normal_gait.mot), built into the library.
const NormativeGait& normal_gait();

inline constexpr int cycle_samples = 101;  // phases 0, 0.01, ..., 1
using CycleCurve = std::array<double, cycle_samples>;

struct LegCurves {
  CycleCurve hip{};    // degrees from rest, over the cycle from this leg's heel strike
  CycleCurve knee{};
  CycleCurve ankle{};
};

// How a foot meets the ground at a phase of its cycle.
enum class FootState { swing, heel, flat, ball };

struct FootEvents {  // phases of the foot's cycle from its heel strike
  double foot_flat = 0.0;
  double heel_off = 0.0;
  double toe_off = 0.0;
};

struct Agreement {  // of a joint's curve with the normative one, the worse of the two legs
  double r = 0.0;    // Pearson correlation
  double rms = 0.0;  // degrees
};

struct GaitAnalysis {
  double cadence = 0.0;         // steps/min
  double cycle_time = 0.0;      // s
  double step_length = 0.0;     // model units
  double velocity = 0.0;        // model units/s
  double double_support = 0.0;  // fraction of the cycle with both feet on the ground
  FootEvents events[2];         // left, right
  double foot_pitch_at_contact = 0.0;  // degrees toes up from rest at the heel strike, the lesser foot's
  double pelvis_vertical = 0.0;  // travel of HumanoidRoot, fraction of body height
  double pelvis_lateral = 0.0;
  double step_width = 0.0;       // between the heels at their strikes, fraction of body height
  double knee_at_contact = 0.0;        // degrees from rest, left leg
  double knee_loading_peak = 0.0;      // the most in 0-20% of the cycle
  double knee_late_stance = 0.0;       // the most in 35-50%
  double knee_swing_peak = 0.0;
  double knee_swing_peak_phase = 0.0;
  double peak_joint_speed = 0.0;       // degrees/s: the fastest any joint turns
  std::string fastest_joint;
  Agreement hip, knee, ankle;

  LegCurves legs[2];                   // left, right
  CycleCurve pelvis_height{};          // HumanoidRoot above its lowest, fraction of body height
  CycleCurve pelvis_side{};            // HumanoidRoot left of its mean, fraction of body height
  std::array<FootState, cycle_samples> feet[2]{};  // over the left foot's cycle
};

// The most samples analyse_walk takes of a cycle: a slow walk (a long cycle) costs no more than a
// brisk one. The normal gait's cycle (1.1 s) is sampled at the full 1200 Hz.
inline constexpr double max_samples_per_cycle = 1400.0;

// Samples `walk` at `fps` (at most max_samples_per_cycle a cycle) from `from` (s) for a little over
// three cycles and measures one whole cycle from its first left heel strike (a foot's first frame
// on the ground after a frame off it), with the contacts the walk reports. Errors: fewer than two
// left heel strikes in that time (a walk that stops), feet that never leave the ground.
Result<GaitAnalysis, std::string> analyse_walk(const Walk& walk, double from = 0.0, double fps = 1200.0,
                                               const NormativeGait& normal = normal_gait());

// The contacts of recorded motion, each contact point (heel, ball; foot.h) on its own:
//   - its speed at a frame is its displacement from contact_speed_window before the frame to as long
//     after (whole frames, at least one, clamped to the motion's ends) over that time; the walking
//     speed is the root's horizontal travel from the first frame to the last over the duration;
//   - the ground is the straight line, along the root's travel, that best fits (least squares) the
//     heights of the points at the frames where they move slower than contact_speed times the
//     walking speed (a capture's floor may slope);
//   - a point is down where it moves slower than that and lies less than contact_height times the
//     body height above the ground;
//   - where a point rests exactly in a stretch down (moves at most rest_displacement times the body
//     height into or out of a frame), it is down there just where it rests, the whole of each rest
//     that meets the stretch: motion without noise (a generated walk) so gets its contacts to the
//     frame, where the thresholds come early or late on a point that stops or starts smoothly. A
//     captured point never rests exactly and keeps the stretch;
//   - a point up for less than shortest_lift between two stretches down is taken as down (noise, no
//     step).
// A heel strike is then a foot's first frame down after a frame with both its points up.
inline constexpr double contact_speed = 0.25;               // of the walking speed
inline constexpr double contact_height = 0.02;              // of the body height
inline constexpr double rest_displacement = 1e-9;           // of the body height
inline constexpr double contact_speed_window = 1.0 / 60.0;  // s, either side of a frame
inline constexpr double shortest_lift = 0.1;                // s

// Recorded motion: `frames`, poses of `skeleton` frame_time s apart, frame i at i * frame_time s.
// The contacts of each frame, by the rule above. Errors: fewer than two frames, a frame time not
// finite and positive, a frame that is not a pose of the skeleton (validate_pose), no H-Anim legs
// and feet (l_/r_ hip, knee, and foot_points), a root that does not travel.
Result<std::vector<FootContacts>, std::string> motion_contacts(const Skeleton& skeleton, std::span<const Pose> frames,
                                                               double frame_time);
// Measures recorded motion as analyse_walk measures a walk, over one whole cycle from its first left
// heel strike, with the contacts motion_contacts derives; the peak joint speed is over all frames.
// Errors: motion_contacts's; fewer than two left heel strikes, or no right one between them; frames
// ending within the right leg's cycle.
Result<GaitAnalysis, std::string> analyse_motion(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time,
                                                 const NormativeGait& normal = normal_gait());

}  // namespace strider::motion

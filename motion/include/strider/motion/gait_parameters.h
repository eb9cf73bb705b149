#pragma once
// The locomotion parameters of a walk and their relations (Memisoglu 2003, section 4.2), with f the
// step frequency in steps/min and H the body height:
//
//   velocity     = step_length * f / 60                          (4.6)
//   step_length  = 0.004 * f * H                                 (4.7)
//   t_cycle      = 2 * t_step = 2 * 60 / f                       (4.8)
//   t_step       = t_stance - t_ds = t_swing + t_ds              (4.9, 4.10)
//   t_ds         = (-0.0016 * f + 0.2908) * t_cycle              (4.11)
//
// A step is the half of the cycle between the two feet's takeoffs; t_ds is one double-support
// period, of which a cycle has two. 4.7 takes step length and body height in the same unit: a 1.75 m
// human at 110 steps/min gets 0.77 m steps (1.41 m/s). Lengths are model units, times seconds,
// angles radians, step frequencies steps/min (the unit of the constants of 4.7 and 4.11).
//
// 4.11 gives no double support at all from 181.75 steps/min, a hair below the 182 cap: there the
// walk has become a run, and a frequency that high needs an explicit double_support_time.

#include <numbers>
#include <optional>
#include <string>

#include "strider/motion/result.h"

namespace strider::motion {

inline constexpr double max_step_frequency = 182.0;      // steps/min, the experimental maximum
// Used when none of velocity, step length and step frequency is given: a comfortable walk, whose
// speed 4.7 scales with body height (1.41 m/s for a 1.75 m human).
inline constexpr double default_step_frequency = 110.0;  // steps/min
// Given velocity, step length and step frequency must satisfy 4.6 to this relative error.
inline constexpr double gait_consistency_tolerance = 1e-6;

// `angle` degrees, in radians.
constexpr double degrees(double angle) { return angle * std::numbers::pi / 180.0; }

// The gait determinants of Saunders, Inman and Eberhart (1953), each an amplitude: the motion swings
// by plus or minus that much about its mean. The upper bounds keep a walk a walk.
inline constexpr double default_pelvic_rotation = degrees(3.0);  // about the vertical; the thesis's value
inline constexpr double max_pelvic_rotation = degrees(15.0);
inline constexpr double default_pelvic_tilt = degrees(5.0);      // swing-side hip drop; the thesis's value
inline constexpr double max_pelvic_tilt = degrees(15.0);
// The pelvis travels some 4-5 cm side to side in normal walking, about +-2.2 cm for a 1.75 m adult.
inline constexpr double default_lateral_displacement_fraction = 0.0125;  // of body height
inline constexpr double max_lateral_displacement_fraction = 0.05;
// Between the two feet's lines, ankle to ankle: some 8-12 cm for a 1.75 m adult, the feet close to
// the line of progression although the hips are twice as far apart.
inline constexpr double default_step_width_fraction = 0.065;  // of body height
inline constexpr double max_step_width_fraction = 0.25;
// The knee's loading-response peak, measured from the rest pose (from straight on a humanoid whose
// knees straighten at rest; the Little's rest bent 18 degrees).
inline constexpr double default_stance_knee_flexion = degrees(15.0);  // Saunders et al.: at foot flat
inline constexpr double max_stance_knee_flexion = degrees(45.0);
// Shoulder flexion-extension in normal walking spans some 30 degrees.
inline constexpr double default_arm_swing = degrees(15.0);
inline constexpr double max_arm_swing = degrees(60.0);

// What the caller fixes; resolve_gait derives the rest.
struct GaitParameters {
  std::optional<double> velocity;             // model units/s
  std::optional<double> step_length;          // model units
  std::optional<double> step_frequency;       // steps/min, in (0, 182]
  std::optional<double> double_support_time;  // t_ds, s, in (0, t_step); 4.11 when absent

  double pelvic_rotation = default_pelvic_rotation;          // radians, in [0, max_pelvic_rotation]
  double pelvic_tilt = default_pelvic_tilt;                  // radians, in [0, max_pelvic_tilt]
  std::optional<double> lateral_displacement;                // model units; default fraction of body height
  std::optional<double> step_width;                          // model units; default fraction of body height
  double stance_knee_flexion = default_stance_knee_flexion;  // radians, in [0, max_stance_knee_flexion]
  double arm_swing = default_arm_swing;                      // radians at the shoulder, in [0, max_arm_swing]
};

// Every parameter of a walk, satisfying 4.6 and 4.8-4.10 exactly.
struct ResolvedGait {
  double velocity = 0.0;             // model units/s
  double step_length = 0.0;          // model units
  double step_frequency = 0.0;       // steps/min
  double double_support_time = 0.0;  // t_ds, s
  double cycle_time = 0.0;           // t_cycle, s
  double step_time = 0.0;            // t_step, s
  double stance_time = 0.0;          // t_stance, s, each foot's time on the ground per cycle
  double swing_time = 0.0;           // t_swing, s
  double double_support_fraction = 0.0;  // of the cycle with both feet down: 2 t_ds / t_cycle

  double pelvic_rotation = 0.0;      // radians
  double pelvic_tilt = 0.0;          // radians
  double lateral_displacement = 0.0; // model units
  double step_width = 0.0;           // model units, between the ankles' lines
  double stance_knee_flexion = 0.0;  // radians
  double arm_swing = 0.0;            // radians

  bool operator==(const ResolvedGait&) const = default;
};

enum class GaitErrorKind {
  bad_value,           // a given value or the body height is not finite or not positive
  inconsistent,        // velocity, step length and step frequency all given, and 4.6 does not hold
  too_fast,            // a step frequency, given or derived, above max_step_frequency
  bad_double_support,  // t_ds, given or from 4.11, not in (0, t_step)
  bad_determinant,     // a gait determinant outside its range
};

struct GaitError {
  GaitErrorKind kind;
  std::string message;  // names the offending parameters and their values
};

// Derives the walk from any consistent subset of velocity, step length and step frequency: 4.6 always
// holds, and 4.7 closes the system when only one of the three is given; with none given, the step
// frequency is default_step_frequency. `body_height` is in model units.
Result<ResolvedGait, GaitError> resolve_gait(const GaitParameters& parameters, double body_height);

}  // namespace strider::motion

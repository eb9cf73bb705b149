// strider: the command-line tool. Exit codes: 0 success, 1 a model that cannot be loaded, 2 bad arguments.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <iostream>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "strider/documents/gltf.h"
#include "strider/documents/motion_document.h"
#include "strider/motion/bvh.h"
#include "strider/motion/clip.h"
#include "strider/motion/default_humanoid.h"
#include "strider/motion/gait_analysis.h"
#include "strider/motion/humanoid_file.h"
#include "strider/motion/humanoid_xml.h"
#include "strider/motion/keyframed_motion.h"
#include "strider/motion/pose.h"
#include "strider/motion/walk.h"
#include "strider/report/gait_report.h"

namespace {

using namespace strider::motion;

constexpr const char* main_help = R"(usage: strider <command> [options]

commands:
  info [FILE]   print a humanoid's joint tree with centres, limits and body height
  fk [FILE]     print the world position and orientation of every joint of a pose, as JSON
  walk [FILE]   generate a walk and print its frames as JSON, or write them as BVH or glTF
  motion FILE   sample a motion document and print its frames as JSON, or write them as BVH
  clip FILE.bvh sample a motion capture, on its own humanoid or retargeted onto another or glTF
  gait-report [FILE]  measure a walk against the normal gait (and a motion capture's, with --clip)
                      and write the gait report page

Without FILE the embedded default humanoid (the thesis's "Little", models/little.xml) is used.
FILE is a humanoid in the thesis's XML format or an H-Anim X3D file, told apart by their content.
"strider <command> --help" describes each command.
)";

constexpr const char* frame_help = R"(
file frame options (for FILE; the embedded humanoid needs none):
  --up AXIS        the file axis pointing up: +x -x +y -y +z -z (default +y)
  --forward AXIS   the file axis the humanoid faces (default +z)
  --scale S        model units per file unit (default 1)
  The thesis's Little file is read with --up -z --forward +x.
)";

constexpr const char* info_help = R"(usage: strider info [FILE] [file frame options]

Prints the humanoid's name, author, joint count, body height (model units) and its joint tree:
each joint's rest centre in the humanoid frame (+Y up, +Z forward, +X the humanoid's left) and
its limits in radians about x, y, z (Euler order R = Rx * Ry * Rz).
)";

constexpr const char* fk_help = R"(usage: strider fk [FILE] [file frame options] [pose options]

Prints, as JSON, every joint's world position (humanoid frame, model units) and world orientation
(a unit quaternion [w, x, y, z]) for the pose given by the options; without them, the rest pose.

pose options:
  --root X,Y,Z          root translation from its rest centre, model units
  --euler JOINT=X,Y,Z   local rotation of JOINT as Euler angles in radians, R = Rx * Ry * Rz
  --quat JOINT=W,X,Y,Z  local rotation of JOINT as a quaternion (normalised for you)
  --random SEED         a random pose: every limited axis at a uniform angle within its limits
)";

constexpr const char* walk_help = R"(usage: strider walk [FILE] [file frame options] [walk options]

Generates a straight walk (thesis 4.2) and prints its frames as JSON: per frame the time (s), the
root translation and each joint's local rotation [w, x, y, z], joints in the order "joints" lists.

walk options:
  --speed V          walking speed, model units/s
  --step-length L    step length, model units
  --cadence F        step frequency, steps/min (at most 182)
                     (give any consistent subset; formulas 4.6-4.11 derive the rest; none: 110 steps/min)
  --seconds S        how long, default 2
  --fps F            frames per second, default 60, at most 1000
  --from-standing    stand until time 0, then start (otherwise the walk is under way at 0)
  --stop-after S     stop at the first heel strike after S seconds and stand
  --json             print the frames as JSON (the default)
  --positions        print each JSON frame with every joint's world position (model units)
  --bvh FILE         write the frames as BVH to FILE instead of printing JSON
  --gltf FILE        write them as glTF 2.0 to FILE instead: binary for FILE.glb, text for FILE.gltf
                     (a node per joint, an animation of their rotations and the root's translation;
                     lengths in model units, taken as metres)
)";

constexpr const char* motion_help = R"(usage: strider motion FILE [--humanoid XML [file frame options]] [motion options]

Reads the motion document FILE (format "strider-motion", documents/MOTION_FORMAT.md: pelvis, ankle and
wrist paths with distance or velocity curves, keyframed joint angles), samples it from 0 to its
duration and prints its frames as JSON like "strider walk": per frame the time (s), the root
translation and each joint's local rotation [w, x, y, z], joints in the order "joints" lists.
A defect in FILE exits 1 with the JSON path of the defect, e.g. $.effectors.left_ankle.path.knots[3].

motion options:
  --humanoid XML     the humanoid the motion moves (default: the embedded Little); the file frame
                     options apply to it
  --fps F            frames per second, default 60, at most 1000
  --positions        print each JSON frame with every joint's world position (model units)
  --bvh OUT          write the frames as BVH to OUT instead of printing JSON
  --gltf OUT         write them as glTF 2.0 to OUT instead: binary for OUT.glb, text for OUT.gltf
                     (a node per joint, an animation of their rotations and the root's translation;
                     lengths in model units, taken as metres)
)";

constexpr const char* gait_report_help = R"(usage: strider gait-report [FILE] [file frame options] [gait options] --out FILE.html

Measures a straight walk of the humanoid as a biomechanics reviewer would (from its joints' world
positions and its feet's contacts, over one gait cycle from the left heel strike) against OpenSim's
normal gait, prints the figures, and writes the gait report page to --out: hip, knee and ankle
angles over the cycle beside the normal curves, the foot contact diagram, the pelvis's excursions
and the table of figures. The page is self-contained HTML with SVG charts. With --clip it measures
a motion capture of a walk the same way, its contacts derived from the feet's heights and speeds
(gait_analysis.h), and shows its curves, contacts, pelvis and figures beside the walk's.

gait options (any consistent subset; formulas 4.6-4.11 derive the rest; none: 110 steps/min):
  --speed V                  walking speed, model units/s
  --step-length L            step length, model units
  --cadence F                step frequency, steps/min (at most 182)
  --double-support S         double support time, s (default formula 4.11)
  --pelvic-rotation DEG      degrees (default 3)
  --pelvic-tilt DEG          degrees (default 5)
  --lateral-displacement D   model units (default 0.0125 of body height)
  --step-width W             model units (default 0.065 of body height)
  --stance-knee-flexion DEG  the knee's loading-response peak from the rest pose, degrees (default 15)
  --arm-swing DEG            degrees (default 15)
  --out FILE                 where to write the page (required)

recorded walk options:
  --clip FILE.bvh            a BVH motion capture of a walk (CMU / MotionBuilder or H-Anim joint
                             names), measured beside the generated walk
  --first-frame N            the clip starts at frame N of the file (default 0; CMU captures want 1:
                             their frame 0 is a standing reference pose)
  --clip-up AXIS, --clip-forward AXIS, --clip-scale S
                             the clip file's frame, as the file frame options are FILE's (default +y,
                             +z, 1: CMU captures need none, or --clip-scale 0.056444 for metres)
)";

constexpr const char* clip_help = R"(usage: strider clip FILE.bvh [file frame options] [clip options]

Reads the BVH motion capture FILE as a humanoid (its hierarchy, CMU / MotionBuilder joint names
mapped to H-Anim's) and a clip (its frames), and samples the clip, on the capture's own humanoid or
retargeted onto another, printing its frames as JSON like "strider walk" or writing BVH or glTF.
The file frame options apply to FILE: CMU captures are +Y up, facing +Z, in 1/0.45 inch (--scale
0.056444 gives metres).

clip options:
  --first-frame N    the clip starts at frame N of the file (default 0; CMU captures want 1: their
                     frame 0 is a standing reference pose)
  --onto XML|little  retarget the clip onto this humanoid (H-Anim frame), or the embedded Little
  --from S, --to S   the span sampled, seconds (default 0 and the clip's duration)
  --loop             past its end the clip starts again, moved on by its travel
  --fps F            frames per second, default 60, at most 1000
  --positions        print each JSON frame with every joint's world position (model units)
  --bvh OUT          write the frames as BVH to OUT instead of printing JSON
  --gltf OUT         write them as glTF 2.0 to OUT instead (.glb binary, .gltf text)
)";

constexpr double max_motion_seconds = 3600.0;

struct UsageError {
  std::string message;
};

struct Arguments {
  std::optional<std::string> file;
  FileFrame frame;
  std::vector<std::pair<std::string, std::string>> options;  // the command's options, in order
  std::vector<std::string> flags;                            // the command's options without a value
  bool help = false;

  bool has(std::string_view flag) const { return std::find(flags.begin(), flags.end(), flag) != flags.end(); }
};

std::vector<double> parse_list(std::string_view text, std::size_t count, std::string_view option) {
  std::vector<double> values;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string_view token = text.substr(at, comma - at);
    double value = 0.0;
    const auto [end, status] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (status != std::errc() || end != token.data() + token.size() || token.empty() || !std::isfinite(value)) {
      throw UsageError{std::string(option) + ": \"" + std::string(token) + "\" is not a finite number"};
    }
    values.push_back(value);
    at = comma + 1;
  }
  if (values.size() != count) {
    throw UsageError{std::string(option) + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(values.size())};
  }
  return values;
}

Arguments parse_arguments(std::span<char*> args, std::initializer_list<std::string_view> pose_options,
                          std::initializer_list<std::string_view> flag_options = {}) {
  Arguments parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string_view arg = args[i];
    if (arg == "--help" || arg == "-h") {
      parsed.help = true;
      continue;
    }
    if (!arg.starts_with("--")) {
      if (parsed.file) throw UsageError{"more than one FILE: \"" + std::string(arg) + "\""};
      parsed.file = std::string(arg);
      continue;
    }
    if (std::find(flag_options.begin(), flag_options.end(), arg) != flag_options.end()) {
      parsed.flags.emplace_back(arg);
      continue;
    }
    const auto equals = arg.find('=');
    const std::string name(arg.substr(0, equals));
    const bool is_pose_option = std::find(pose_options.begin(), pose_options.end(), name) != pose_options.end();
    if (name != "--up" && name != "--forward" && name != "--scale" && !is_pose_option) {
      throw UsageError{"unknown option \"" + name + "\""};
    }
    std::string value;
    if (equals != std::string_view::npos) {
      value = std::string(arg.substr(equals + 1));
    } else {
      if (i + 1 == args.size()) throw UsageError{name + ": missing value"};
      value = args[++i];
    }
    if (name == "--up" || name == "--forward") {
      SignedAxis axis{};
      if (!parse_signed_axis(value, axis)) throw UsageError{name + ": \"" + value + "\" is not one of +x -x +y -y +z -z"};
      (name == "--up" ? parsed.frame.up : parsed.frame.forward) = axis;
    } else if (name == "--scale") {
      parsed.frame.scale = parse_list(value, 1, name)[0];
    } else {
      parsed.options.emplace_back(name, value);
    }
  }
  if (!is_valid(parsed.frame)) throw UsageError{"--up and --forward must be perpendicular, --scale positive"};
  return parsed;
}

std::optional<SharedSkeleton> load(const Arguments& args) {
  if (!args.file) return little_humanoid();
  auto raw = read_humanoid_file(*args.file, args.frame);
  if (!raw) {
    std::cerr << "strider: " << raw.error().message << "\n";
    return std::nullopt;
  }
  for (const std::string& note : raw.value().notes) std::cerr << "strider: " << note << "\n";
  auto skeleton = Skeleton::build(raw.value());
  if (!skeleton) {
    std::cerr << "strider: " << skeleton.error().message << "\n";
    return std::nullopt;
  }
  return std::make_shared<const Skeleton>(std::move(skeleton).value());
}

std::string format_limits(const JointLimits& limits) {
  std::string text;
  for (int axis = 0; axis < 3; ++axis) {
    const auto& range = limits.per_axis[axis];
    if (!range) continue;
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, " %c[%.4f, %.4f]", "xyz"[axis], range->lower, range->upper);
    text += buffer;
  }
  return text;
}

int run_info(const Skeleton& skeleton) {
  std::printf("humanoid  %s\nauthor    %s\njoints    %zu\nheight    %.4f model units\n", skeleton.name().c_str(),
              skeleton.author().c_str(), skeleton.joint_count(), skeleton.body_height());
  std::printf("frame     +Y up, +Z forward, +X the humanoid's left; limits in radians, R = Rx * Ry * Rz\n\n");
  std::vector<int> depth(skeleton.joint_count(), 0);
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const int parent = skeleton.parents()[i];
    depth[i] = parent == no_parent ? 0 : depth[parent] + 1;
    const glm::dvec3& c = skeleton.rest_centres()[i];
    const std::string label = std::string(2 * depth[i], ' ') + skeleton.joint_names()[i];
    std::printf("%-28s % .4f % .4f % .4f%s\n", label.c_str(), c.x, c.y, c.z,
                format_limits(skeleton.limits()[i]).c_str());
  }
  for (const Site& site : skeleton.sites()) {
    std::printf("site %s on %s\n", site.name.c_str(), skeleton.joint_names()[site.joint].c_str());
  }
  return 0;
}

int joint_index(const Skeleton& skeleton, std::string_view name, std::string_view option) {
  const auto index = skeleton.find_joint(name);
  if (!index) throw UsageError{std::string(option) + ": no joint \"" + std::string(name) + "\" in " + skeleton.name()};
  return *index;
}

void set_random_pose(const Skeleton& skeleton, const std::string& seed_text, Pose& pose) {
  std::uint64_t seed = 0;
  const auto [end, status] = std::from_chars(seed_text.data(), seed_text.data() + seed_text.size(), seed);
  if (status != std::errc() || end != seed_text.data() + seed_text.size()) {
    throw UsageError{"--random: \"" + seed_text + "\" is not a non-negative integer"};
  }
  std::mt19937_64 random(seed);
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    glm::dvec3 euler(0.0);
    for (int axis = 0; axis < 3; ++axis) {
      if (const auto& range = skeleton.limits()[i].per_axis[axis]) {
        euler[axis] = std::uniform_real_distribution<double>(range->lower, range->upper)(random);
      }
    }
    pose.local_rotations[i] = rotation_from_euler(euler);
  }
}

Pose build_pose(const Skeleton& skeleton, const Arguments& args) {
  Pose pose(skeleton);
  for (const auto& [option, value] : args.options) {
    if (option == "--random") {
      set_random_pose(skeleton, value, pose);
      continue;
    }
    if (option == "--root") {
      const auto v = parse_list(value, 3, option);
      pose.root_translation = {v[0], v[1], v[2]};
      continue;
    }
    const auto equals = value.find('=');
    if (equals == std::string::npos) throw UsageError{option + ": expected JOINT=values, got \"" + value + "\""};
    const int joint = joint_index(skeleton, value.substr(0, equals), option);
    const std::string_view numbers = std::string_view(value).substr(equals + 1);
    if (option == "--euler") {
      const auto v = parse_list(numbers, 3, option);
      pose.local_rotations[joint] = rotation_from_euler({v[0], v[1], v[2]});
    } else {
      const auto v = parse_list(numbers, 4, option);
      const glm::dquat q(v[0], v[1], v[2], v[3]);
      if (glm::length(q) < 1e-12) throw UsageError{option + ": the quaternion is zero"};
      pose.local_rotations[joint] = glm::normalize(q);
    }
  }
  return pose;
}

int run_fk(const Skeleton& skeleton, const Pose& pose) {
  WorldPose world(skeleton);
  forward_kinematics(skeleton, pose, world);
  // One joint a line: readable, and still one JSON document.
  const glm::dvec3& t = pose.root_translation;
  std::cout << "{\"humanoid\": " << nlohmann::json(skeleton.name()).dump()
            << ",\n \"frame\": \"+Y up, +Z forward, +X left; model units\",\n \"root_translation\": "
            << nlohmann::json({t.x, t.y, t.z}).dump() << ",\n \"joints\": [\n";
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const glm::dvec3& p = world.positions[i];
    const glm::dquat& q = world.orientations[i];
    nlohmann::ordered_json joint = {{"name", skeleton.joint_names()[i]},
                                    {"position", {p.x, p.y, p.z}},
                                    {"orientation", {q.w, q.x, q.y, q.z}}};
    std::cout << "  " << joint.dump() << (i + 1 < skeleton.joint_count() ? ",\n" : "\n");
  }
  std::cout << " ]}\n";
  return 0;
}

double option_value(const Arguments& args, std::string_view option, double fallback) {
  double value = fallback;
  for (const auto& [name, text] : args.options) {
    if (name == option) value = parse_list(text, 1, option)[0];
  }
  return value;
}

std::optional<std::string> read_text(const std::string& path, std::size_t limit) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  // One byte past the limit, so the reader can tell a file that is too large.
  std::string text(limit + 1, '\0');
  file.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (file.bad()) return std::nullopt;
  text.resize(static_cast<std::size_t>(file.gcount()));
  return text;
}

// Where the frames go: to the files of --bvh and --gltf, or printed as JSON.
struct FrameOutput {
  std::optional<std::string> bvh;
  std::optional<std::string> gltf;
  strider::documents::GltfContainer container = strider::documents::GltfContainer::glb;
  bool positions = false;  // JSON frames with every joint's world position
};

strider::documents::GltfContainer container_of(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  if (extension == ".glb") return strider::documents::GltfContainer::glb;
  if (extension == ".gltf") return strider::documents::GltfContainer::gltf;
  throw UsageError{"--gltf: \"" + path + "\" ends in neither .glb (binary glTF) nor .gltf (glTF text)"};
}

FrameOutput frame_output_of(const Arguments& args) {
  FrameOutput output;
  for (const auto& [name, path] : args.options) {
    if (name == "--bvh") output.bvh = path;
    if (name == "--gltf") output.gltf = path;
  }
  if (output.gltf) output.container = container_of(*output.gltf);
  output.positions = args.has("--positions");
  if ((output.bvh || output.gltf) && (args.has("--json") || output.positions)) {
    throw UsageError{"--json and --positions print JSON, --bvh and --gltf write files: choose one"};
  }
  return output;
}

int write_file(const std::string& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary);
  file << bytes;
  if (!file) {
    std::cerr << "strider: cannot write " << path << "\n";
    return 1;
  }
  return 0;
}

// Writes the BVH and glTF files of `output`; the glTF's animation is called `animation`.
int write_files(const Skeleton& skeleton, const std::vector<Pose>& frames, double fps, const FrameOutput& output,
                const std::string& animation) {
  try {
    if (output.bvh && write_file(*output.bvh, write_bvh(skeleton, frames, 1.0 / fps)) != 0) return 1;
    if (!output.gltf) return 0;
    return write_file(*output.gltf, strider::documents::write_gltf(skeleton, frames, 1.0 / fps,
                                                                   {.container = output.container, .animation_name = animation}));
  } catch (const std::invalid_argument& error) {
    std::cerr << "strider: " << error.what() << "\n";
    return 1;
  }
}

// Writes `frames` to the files of `output`, or prints them as JSON after the fields of `header`.
int write_frames(const Skeleton& skeleton, const std::vector<Pose>& frames, double fps, const FrameOutput& output,
                 nlohmann::ordered_json header, const std::string& animation) {
  if (output.bvh || output.gltf) return write_files(skeleton, frames, fps, output, animation);
  header["joints"] = skeleton.joint_names();
  const std::string head = header.dump();
  std::cout << head.substr(0, head.size() - 1) << ",\n \"frames\": [\n";
  WorldPose world(skeleton);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    nlohmann::json rotations = nlohmann::json::array();
    for (const glm::dquat& q : frames[i].local_rotations) rotations.push_back({q.w, q.x, q.y, q.z});
    const glm::dvec3& t = frames[i].root_translation;
    nlohmann::ordered_json frame = {{"time", static_cast<double>(i) / fps}, {"root_translation", {t.x, t.y, t.z}},
                                    {"rotations", rotations}};
    if (output.positions) {
      forward_kinematics(skeleton, frames[i], world);
      nlohmann::json positions = nlohmann::json::array();
      for (const glm::dvec3& p : world.positions) positions.push_back({p.x, p.y, p.z});
      frame["positions"] = std::move(positions);
    }
    std::cout << "  " << frame.dump() << (i + 1 < frames.size() ? ",\n" : "\n");
  }
  std::cout << " ]}\n";
  return 0;
}

int run_walk(const SharedSkeleton& skeleton, const Arguments& args) {
  GaitParameters parameters;
  for (const auto& [name, text] : args.options) {
    if (name == "--speed") parameters.velocity = parse_list(text, 1, name)[0];
    if (name == "--step-length") parameters.step_length = parse_list(text, 1, name)[0];
    if (name == "--cadence") parameters.step_frequency = parse_list(text, 1, name)[0];
  }
  const double seconds = option_value(args, "--seconds", 2.0);
  const double fps = option_value(args, "--fps", 60.0);
  if (!(seconds > 0.0 && seconds <= 3600.0)) throw UsageError{"--seconds: must be in (0, 3600]"};
  if (!(fps > 0.0 && fps <= 1000.0)) throw UsageError{"--fps: must be in (0, 1000]"};
  const FrameOutput output = frame_output_of(args);
  auto gait = resolve_gait(parameters, skeleton->body_height());
  if (!gait) throw UsageError{gait.error().message};
  WalkEnds ends;
  ends.from_standing = args.has("--from-standing");
  for (const auto& [name, text] : args.options) {
    if (name == "--stop-after") ends.stop_after = parse_list(text, 1, name)[0];
  }
  auto walk = Walk::build(skeleton, gait.value(), std::nullopt, ends);
  if (!walk) {
    std::cerr << "strider: " << walk.error() << "\n";
    return 1;
  }
  std::vector<Pose> frames;
  for (std::size_t i = 0; static_cast<double>(i) / fps <= seconds; ++i) {
    walk.value().sample(static_cast<double>(i) / fps, frames.emplace_back(*skeleton));
  }
  const ResolvedGait& g = gait.value();
  const nlohmann::ordered_json header = {
      {"humanoid", skeleton->name()},
      {"fps", fps},
      {"gait", {{"velocity", g.velocity}, {"step_length", g.step_length}, {"step_frequency", g.step_frequency},
                {"double_support_time", g.double_support_time}}}};
  return write_frames(*skeleton, frames, fps, output, header, "walk");
}

// The BVH file's clip, from frame `first` on (with the clip command, below).
std::optional<Clip> load_clip(const std::string& path, const FileFrame& frame, std::size_t first);

bool is_clip_option(std::string_view name) {
  return name == "--clip" || name == "--first-frame" || name == "--clip-up" || name == "--clip-forward" || name == "--clip-scale";
}

// The clip file's frame: --clip-up, --clip-forward and --clip-scale, read as the file frame options.
FileFrame clip_frame_of(const Arguments& args) {
  FileFrame frame;
  for (const auto& [name, value] : args.options) {
    if (name == "--clip-scale") frame.scale = parse_list(value, 1, name)[0];
    if (name != "--clip-up" && name != "--clip-forward") continue;
    SignedAxis axis{};
    if (!parse_signed_axis(value, axis)) throw UsageError{name + ": \"" + value + "\" is not one of +x -x +y -y +z -z"};
    (name == "--clip-up" ? frame.up : frame.forward) = axis;
  }
  if (!is_valid(frame)) throw UsageError{"--clip-up and --clip-forward must be perpendicular, --clip-scale positive"};
  return frame;
}

// Measures the walk of the --clip file as recorded motion into `recorded`, which stays empty without
// --clip. Returns the exit code: 0, or 1 when the clip cannot be read or measured.
int measure_clip(const Arguments& args, std::optional<strider::report::RecordedGait>& recorded) {
  std::optional<std::string> path;
  bool clip_options = false;
  for (const auto& [name, value] : args.options) {
    if (name == "--clip") path = value;
    clip_options = clip_options || is_clip_option(name);
  }
  if (!path) {
    if (clip_options) throw UsageError{"--first-frame, --clip-up, --clip-forward and --clip-scale need --clip FILE.bvh"};
    return 0;
  }
  const double first = option_value(args, "--first-frame", 0.0);
  if (!(first >= 0.0 && first == std::floor(first) && first < 1e9)) throw UsageError{"--first-frame: expected a frame index"};
  const auto clip = load_clip(*path, clip_frame_of(args), static_cast<std::size_t>(first));
  if (!clip) return 1;
  std::vector<Pose> frames;
  for (std::size_t f = 0; f < clip->frame_count(); ++f) frames.push_back(clip->frame(f));
  auto analysis = analyse_motion(clip->skeleton(), frames, clip->frame_time());
  if (!analysis) {
    std::cerr << "strider: " << *path << ": " << analysis.error() << "\n";
    return 1;
  }
  recorded = {std::filesystem::path(*path).filename().string(), clip->skeleton().body_height(), std::move(analysis).value()};
  return 0;
}

// Prints the figures of `a`, the first line after `who`.
void print_figures(const std::string& who, const GaitAnalysis& a) {
  std::printf("%s: %.1f steps/min, step %.4f units, %.4f units/s, double support %.1f%%\n", who.c_str(), a.cadence,
              a.step_length, a.velocity, 100.0 * a.double_support);
  std::printf("heel-off %.1f%%, toe-off %.1f%%, foot pitch at contact %.1f deg, pelvis vertical %.2f%%, step width %.2f%%\n",
              100.0 * a.events[0].heel_off, 100.0 * a.events[0].toe_off, a.foot_pitch_at_contact, 100.0 * a.pelvis_vertical,
              100.0 * a.step_width);
  std::printf("against the normal gait: hip r %.3f RMS %.1f deg, knee r %.3f RMS %.1f deg, ankle r %.3f RMS %.1f deg\n",
              a.hip.r, a.hip.rms, a.knee.r, a.knee.rms, a.ankle.r, a.ankle.rms);
  std::printf("peak joint speed %.0f deg/s (%s)\n", a.peak_joint_speed, a.fastest_joint.c_str());
}

int run_gait_report(const SharedSkeleton& skeleton, const Arguments& args) {
  GaitParameters parameters;
  std::optional<std::string> out;
  for (const auto& [name, text] : args.options) {
    if (name == "--out") {
      out = text;
      continue;
    }
    if (is_clip_option(name)) continue;  // measure_clip's
    const double value = parse_list(text, 1, name)[0];
    if (name == "--speed") parameters.velocity = value;
    if (name == "--step-length") parameters.step_length = value;
    if (name == "--cadence") parameters.step_frequency = value;
    if (name == "--double-support") parameters.double_support_time = value;
    if (name == "--pelvic-rotation") parameters.pelvic_rotation = degrees(value);
    if (name == "--pelvic-tilt") parameters.pelvic_tilt = degrees(value);
    if (name == "--lateral-displacement") parameters.lateral_displacement = value;
    if (name == "--step-width") parameters.step_width = value;
    if (name == "--stance-knee-flexion") parameters.stance_knee_flexion = degrees(value);
    if (name == "--arm-swing") parameters.arm_swing = degrees(value);
  }
  if (!out) throw UsageError{"gait-report: missing --out FILE"};
  auto gait = resolve_gait(parameters, skeleton->body_height());
  if (!gait) throw UsageError{gait.error().message};
  std::optional<strider::report::RecordedGait> recorded;
  if (measure_clip(args, recorded) != 0) return 1;
  auto walk = Walk::build(skeleton, gait.value());
  if (!walk) {
    std::cerr << "strider: " << walk.error() << "\n";
    return 1;
  }
  auto analysis = analyse_walk(walk.value());
  if (!analysis) {
    std::cerr << "strider: " << analysis.error() << "\n";
    return 1;
  }
  print_figures("humanoid " + skeleton->name(), analysis.value());
  if (recorded) print_figures("clip " + recorded->name, recorded->analysis);
  std::ofstream file(*out, std::ios::binary);
  file << strider::report::gait_report_html({skeleton->name(), skeleton->body_height(), gait.value(), analysis.value(), recorded});
  if (!file) {
    std::cerr << "strider: cannot write " << *out << "\n";
    return 1;
  }
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

int run_motion(const Arguments& args) {
  if (!args.file) throw UsageError{"motion: missing FILE"};
  const double fps = option_value(args, "--fps", 60.0);
  if (!(fps > 0.0 && fps <= 1000.0)) throw UsageError{"--fps: must be in (0, 1000]"};
  const FrameOutput output = frame_output_of(args);
  Arguments humanoid = args;
  humanoid.file.reset();
  for (const auto& [name, path] : args.options) {
    if (name == "--humanoid") humanoid.file = path;
  }
  const auto skeleton = load(humanoid);
  if (!skeleton) return 1;
  const std::string& file = *args.file;
  const auto text = read_text(file, strider::documents::max_motion_document_bytes);
  if (!text) {
    std::cerr << "strider: " << file << ": cannot read\n";
    return 1;
  }
  auto spec = strider::documents::read_motion_document(*text, **skeleton);
  if (!spec) {
    std::cerr << "strider: " << file << ": " << spec.error().path << ": " << spec.error().message << "\n";
    return 1;
  }
  auto motion = KeyframedMotion::build(*skeleton, std::move(spec).value());
  if (!motion) {
    std::cerr << "strider: " << file << ": " << motion.error() << "\n";
    return 1;
  }
  const double duration = motion.value().duration();
  if (duration > max_motion_seconds) {
    std::cerr << "strider: " << file << ": $.duration: expected at most " << max_motion_seconds
              << " seconds to sample, got " << duration << "\n";
    return 1;
  }
  std::vector<Pose> frames;
  for (std::size_t i = 0; static_cast<double>(i) / fps <= duration; ++i) {
    motion.value().sample(static_cast<double>(i) / fps, frames.emplace_back(**skeleton));
  }
  const nlohmann::ordered_json header = {{"humanoid", (*skeleton)->name()}, {"fps", fps}, {"duration", duration}};
  return write_frames(**skeleton, frames, fps, output, header, "motion");
}

// The BVH file's clip, from frame `first` on.
std::optional<Clip> load_clip(const std::string& path, const FileFrame& frame, std::size_t first) {
  const auto animation = read_bvh_file(path);
  if (!animation) {
    std::cerr << "strider: " << animation.error().message << "\n";
    return std::nullopt;
  }
  auto capture = humanoid_from_bvh(animation.value(), path, frame);
  if (!capture) {
    std::cerr << "strider: " << capture.error().message << "\n";
    return std::nullopt;
  }
  BvhClipFrames& frames = capture.value().frames;
  if (first >= frames.frame_count()) {
    throw UsageError{"--first-frame: the file has " + std::to_string(frames.frame_count()) + " frames"};
  }
  frames.start_at(first);
  auto skeleton = Skeleton::build(capture.value().humanoid);
  if (!skeleton) {
    std::cerr << "strider: " << skeleton.error().message << "\n";
    return std::nullopt;
  }
  auto clip = Clip::build(std::make_shared<const Skeleton>(std::move(skeleton).value()), frames);
  if (!clip) {
    std::cerr << "strider: " << path << ": " << clip.error() << "\n";
    return std::nullopt;
  }
  return std::move(clip).value();
}

int run_clip(const Arguments& args) {
  if (!args.file) throw UsageError{"clip: missing FILE"};
  const double fps = option_value(args, "--fps", 60.0);
  if (!(fps > 0.0 && fps <= 1000.0)) throw UsageError{"--fps: must be in (0, 1000]"};
  const double first = option_value(args, "--first-frame", 0.0);
  if (!(first >= 0.0 && first == std::floor(first) && first < 1e9)) throw UsageError{"--first-frame: expected a frame index"};
  const FrameOutput output = frame_output_of(args);
  const auto clip = load_clip(*args.file, args.frame, static_cast<std::size_t>(first));
  if (!clip) return 1;
  const double from = option_value(args, "--from", 0.0);
  const double to = option_value(args, "--to", clip->duration());
  if (!(from >= 0.0 && to >= from && to - from <= max_motion_seconds)) {
    throw UsageError{"--from, --to: expected 0 <= from <= to, at most " + std::to_string(max_motion_seconds) + " s apart"};
  }
  SharedSkeleton target = clip->shared_skeleton();
  for (const auto& [name, value] : args.options) {
    if (name != "--onto") continue;
    Arguments onto;
    if (value != "little") onto.file = value;
    const auto skeleton = load(onto);
    if (!skeleton) return 1;
    target = *skeleton;
  }
  auto player = ClipPlayer::build(std::make_shared<const Clip>(*clip), target);
  if (!player) {
    std::cerr << "strider: cannot retarget the clip onto " << target->name() << ": " << player.error() << "\n";
    return 1;
  }
  const bool loop = args.has("--loop");
  std::vector<Pose> frames;
  for (std::size_t i = 0; static_cast<double>(i) / fps <= to - from + 1e-9; ++i) {
    player.value().sample(from + static_cast<double>(i) / fps, loop, frames.emplace_back(*target));
  }
  const nlohmann::ordered_json header = {{"humanoid", target->name()}, {"fps", fps}, {"duration", clip->duration()}};
  return write_frames(*target, frames, fps, output, header, "clip");
}

int run(int argc, char** argv) {
  if (argc < 2) throw UsageError{"missing command"};
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << main_help;
    return 0;
  }
  const std::span<char*> rest(argv + 2, static_cast<std::size_t>(argc - 2));
  if (command == "info") {
    const Arguments args = parse_arguments(rest, {});
    if (args.help) {
      std::cout << info_help << frame_help;
      return 0;
    }
    const auto skeleton = load(args);
    return skeleton ? run_info(**skeleton) : 1;
  }
  if (command == "fk") {
    const Arguments args = parse_arguments(rest, {"--root", "--euler", "--quat", "--random"});
    if (args.help) {
      std::cout << fk_help << frame_help;
      return 0;
    }
    const auto skeleton = load(args);
    return skeleton ? run_fk(**skeleton, build_pose(**skeleton, args)) : 1;
  }
  if (command == "walk") {
    const Arguments args = parse_arguments(rest, {"--speed", "--step-length", "--cadence", "--seconds", "--fps", "--bvh",
                                                  "--gltf", "--stop-after"},
                                           {"--json", "--positions", "--from-standing"});
    if (args.help) {
      std::cout << walk_help << frame_help;
      return 0;
    }
    const auto skeleton = load(args);
    return skeleton ? run_walk(*skeleton, args) : 1;
  }
  if (command == "gait-report") {
    const Arguments args = parse_arguments(rest, {"--speed", "--step-length", "--cadence", "--double-support",
                                                  "--pelvic-rotation", "--pelvic-tilt", "--lateral-displacement",
                                                  "--step-width", "--stance-knee-flexion", "--arm-swing", "--out", "--clip",
                                                  "--first-frame", "--clip-up", "--clip-forward", "--clip-scale"});
    if (args.help) {
      std::cout << gait_report_help << frame_help;
      return 0;
    }
    const auto skeleton = load(args);
    return skeleton ? run_gait_report(*skeleton, args) : 1;
  }
  if (command == "clip") {
    const Arguments args = parse_arguments(rest, {"--first-frame", "--onto", "--from", "--to", "--fps", "--bvh", "--gltf"},
                                           {"--loop", "--positions"});
    if (args.help) {
      std::cout << clip_help << frame_help;
      return 0;
    }
    return run_clip(args);
  }
  if (command == "motion") {
    const Arguments args = parse_arguments(rest, {"--humanoid", "--fps", "--bvh", "--gltf"}, {"--positions"});
    if (args.help) {
      std::cout << motion_help << frame_help;
      return 0;
    }
    return run_motion(args);
  }
  throw UsageError{"unknown command \"" + std::string(command) + "\""};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& error) {
    std::cerr << "strider: " << error.message << "\n" << "run \"strider --help\" for usage\n";
    return 2;
  }
}

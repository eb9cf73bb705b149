#include "strider/motion/bvh.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include <glm/geometric.hpp>

#include "strider/motion/joint_limits.h"

namespace strider::motion {
namespace {

constexpr std::array<std::string_view, 6> channel_names = {"Xposition", "Yposition", "Zposition",
                                                           "Xrotation", "Yrotation", "Zrotation"};
constexpr std::size_t max_channels_per_joint = channel_names.size();

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

// Removes and returns the first whitespace-separated word of `text`; empty when there is none.
std::string_view next_word(std::string_view& text) {
  text = trim(text);
  std::size_t end = 0;
  while (end < text.size() && !is_space(text[end])) ++end;
  const std::string_view word = text.substr(0, end);
  text.remove_prefix(end);
  return word;
}

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [&](char x, char y) { return lower(x) == lower(y); });
}

std::optional<BvhChannel> parse_channel(std::string_view name) {
  for (std::size_t i = 0; i < channel_names.size(); ++i) {
    if (equal_ignoring_case(name, channel_names[i])) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

std::optional<double> parse_number(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (code != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::size_t> parse_count(std::string_view text) {
  std::size_t value = 0;
  const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (code != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::string in_quotes(std::string_view text) { return std::string("\"").append(text).append("\""); }

// A word read, for an error message.
std::string shown(std::string_view word) { return word.empty() ? "the end of the input" : in_quotes(word); }

class Reader {
 public:
  Reader(std::string_view text, std::string label) : text_(text), label_(std::move(label)) {}

  std::optional<BvhError> read(BvhAnimation& out) {
    if (auto e = expect("HIERARCHY")) return e;
    if (auto e = expect("ROOT")) return e;
    if (auto e = read_joint(no_parent, out)) return e;
    const std::string_view keyword = token();
    if (keyword == "MOTION") return read_motion(out);
    if (keyword.empty()) return error(BvhErrorKind::missing_motion, "no MOTION section after the hierarchy");
    if (keyword == "ROOT") return error(BvhErrorKind::bad_syntax, "a second ROOT: only one hierarchy is supported");
    return error(BvhErrorKind::bad_syntax, std::string("expected MOTION, got ").append(in_quotes(keyword)));
  }

 private:
  // The next whitespace-separated word, empty at the end of the text.
  std::string_view token() {
    while (position_ < text_.size() && is_space(text_[position_])) {
      if (text_[position_] == '\n') ++next_line_;
      ++position_;
    }
    line_ = next_line_;
    const std::size_t start = position_;
    while (position_ < text_.size() && !is_space(text_[position_])) ++position_;
    return text_.substr(start, position_ - start);
  }

  // The rest of the current line, trimmed; moves to the start of the next line.
  std::string_view rest_of_line() {
    line_ = next_line_;
    const std::size_t end = std::min(text_.find('\n', position_), text_.size());
    const std::string_view line = text_.substr(position_, end - position_);
    position_ = end;
    if (position_ < text_.size()) {
      ++position_;
      ++next_line_;
    }
    return trim(line);
  }

  bool at_end() const { return position_ >= text_.size(); }

  BvhError error(BvhErrorKind kind, std::string_view what) const { return error_at(line_, kind, what); }
  BvhError error_at(int line, BvhErrorKind kind, std::string_view what) const {
    return {kind, std::string(label_).append(":").append(std::to_string(line)).append(": ").append(what)};
  }

  std::optional<BvhError> expect(std::string_view keyword) {
    const std::string_view word = token();
    if (word == keyword) return std::nullopt;
    return error(BvhErrorKind::bad_syntax, std::string("expected ")
                                               .append(keyword)
                                               .append(", got ")
                                               .append(shown(word)));
  }

  std::optional<BvhError> read_vector(glm::dvec3& vector) {
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view word = token();
      const auto value = parse_number(word);
      if (!value) return error(BvhErrorKind::bad_number, std::string("expected a number, got ").append(shown(word)));
      vector[axis] = *value;
    }
    return std::nullopt;
  }

  std::optional<BvhError> read_joint(int parent, BvhAnimation& out) {
    if (out.joints.size() == max_joints) {
      return error(BvhErrorKind::too_large,
                   std::string("more than ").append(std::to_string(max_joints)).append(" joints"));
    }
    const std::string_view name = rest_of_line();
    if (name.empty()) return error(BvhErrorKind::bad_syntax, "a joint without a name");
    const int index = static_cast<int>(out.joints.size());
    out.joints.push_back({std::string(name), parent, glm::dvec3(0.0), {}, out.channel_count, std::nullopt});
    if (auto e = expect("{")) return e;
    if (auto e = expect("OFFSET")) return e;
    if (auto e = read_vector(out.joints[index].offset)) return e;

    std::string_view word = token();
    if (word == "CHANNELS") {
      if (auto e = read_channels(out.joints[index])) return e;
      out.channel_count += out.joints[index].channels.size();
      word = token();
    }
    for (; word != "}"; word = token()) {
      std::optional<BvhError> e;
      if (word == "JOINT") {
        e = read_joint(index, out);
      } else if (word == "End") {
        e = read_end_site(out.joints[index]);
      } else {
        e = error(BvhErrorKind::bad_syntax, std::string("expected JOINT, End Site or }, got ")
                                                .append(shown(word))
                                                .append(" in joint ")
                                                .append(in_quotes(out.joints[index].name)));
      }
      if (e) return e;
    }
    return std::nullopt;
  }

  std::optional<BvhError> read_channels(BvhJoint& joint) {
    const std::string_view count_word = token();
    const auto count = parse_count(count_word);
    if (!count || *count > max_channels_per_joint) {
      return error(BvhErrorKind::bad_number, std::string("CHANNELS count must be 0 to ")
                                                 .append(std::to_string(max_channels_per_joint))
                                                 .append(", got ")
                                                 .append(shown(count_word)));
    }
    for (std::size_t i = 0; i < *count; ++i) {
      const std::string_view word = token();
      const auto channel = parse_channel(word);
      const bool repeated =
          channel && std::find(joint.channels.begin(), joint.channels.end(), *channel) != joint.channels.end();
      if (!channel || repeated) {
        return error(BvhErrorKind::unknown_channel, std::string(repeated ? "channel " : "unknown channel ")
                                                        .append(shown(word))
                                                        .append(repeated ? " twice" : "")
                                                        .append(" in joint ")
                                                        .append(in_quotes(joint.name)));
      }
      joint.channels.push_back(*channel);
    }
    return std::nullopt;
  }

  std::optional<BvhError> read_end_site(BvhJoint& joint) {
    if (auto e = expect("Site")) return e;
    if (joint.end_site) {
      return error(BvhErrorKind::bad_syntax, std::string("a second End Site in joint ").append(in_quotes(joint.name)));
    }
    glm::dvec3 offset(0.0);
    if (auto e = expect("{")) return e;
    if (auto e = expect("OFFSET")) return e;
    if (auto e = read_vector(offset)) return e;
    if (auto e = expect("}")) return e;
    joint.end_site = offset;
    return std::nullopt;
  }

  std::optional<BvhError> read_motion(BvhAnimation& out) {
    if (auto e = expect("Frames:")) return e;
    const std::string_view count_word = token();
    const int frames_line = line_;
    const auto frame_count = parse_count(count_word);
    if (!frame_count) {
      return error(BvhErrorKind::bad_number, std::string("expected a frame count, got ").append(shown(count_word)));
    }
    if (auto e = expect("Frame")) return e;
    if (auto e = expect("Time:")) return e;
    const std::string_view time_word = token();
    const auto frame_time = parse_number(time_word);
    if (!frame_time || *frame_time <= 0.0) {
      return error(BvhErrorKind::bad_number,
                   std::string("the frame time must be a positive number, got ").append(shown(time_word)));
    }
    if (const std::string_view rest = rest_of_line(); !rest.empty()) {
      return error(BvhErrorKind::bad_syntax,
                   std::string("unexpected ").append(in_quotes(rest)).append(" after the frame time"));
    }
    out.frame_count = *frame_count;
    out.frame_time = *frame_time;

    std::size_t frames_read = 0;
    while (!at_end()) {
      const std::string_view line = rest_of_line();
      if (line.empty()) continue;
      if (frames_read == out.frame_count) {
        return error(BvhErrorKind::wrong_value_count,
                     std::string("more frame lines than Frames: ").append(std::to_string(out.frame_count)));
      }
      if (auto e = read_frame(line, ++frames_read, out)) return e;
    }
    if (frames_read == out.frame_count) return std::nullopt;
    return error_at(frames_line, BvhErrorKind::wrong_value_count, std::string("Frames: ")
                                                                      .append(std::to_string(out.frame_count))
                                                                      .append(" but ")
                                                                      .append(std::to_string(frames_read))
                                                                      .append(" frame lines"));
  }

  // Frame number `frame` (from 1) is `line`.
  std::optional<BvhError> read_frame(std::string_view line, std::size_t frame, BvhAnimation& out) {
    const auto frame_error = [&](BvhErrorKind kind, std::string_view what) {
      return error(kind, std::string("frame ").append(std::to_string(frame)).append(what));
    };
    std::size_t count = 0;
    for (std::string_view word = next_word(line); !word.empty(); word = next_word(line), ++count) {
      const auto value = parse_number(word);
      if (!value) {
        return frame_error(BvhErrorKind::bad_number, std::string(": ").append(in_quotes(word)).append(" is not a number"));
      }
      out.values.push_back(*value);
    }
    if (count == out.channel_count) return std::nullopt;
    return frame_error(BvhErrorKind::wrong_value_count, std::string(" has ")
                                                            .append(std::to_string(count))
                                                            .append(" values, expected ")
                                                            .append(std::to_string(out.channel_count)));
  }

  std::string_view text_;
  std::string label_;
  std::size_t position_ = 0;
  int line_ = 1;       // the line of the last word or line read, for errors
  int next_line_ = 1;  // the line at position_
};

BvhError too_large(const std::string& label, std::uintmax_t size) {
  return {BvhErrorKind::too_large, std::string(label)
                                       .append(": input is ")
                                       .append(std::to_string(size))
                                       .append(" bytes, over the limit of ")
                                       .append(std::to_string(max_bvh_bytes))
                                       .append(" bytes")};
}

void append_number(std::string& out, double value) {
  char text[400];  // holds any finite double in fixed notation
  const auto result = std::to_chars(text, text + sizeof text, value + 0.0, std::chars_format::fixed);  // + 0.0: no -0
  out.append(text, result.ptr);
}

void append_vector(std::string& out, const glm::dvec3& vector) {
  for (int axis = 0; axis < 3; ++axis) {
    out.append(" ");
    append_number(out, vector[axis]);
  }
}

class Writer {
 public:
  explicit Writer(const Skeleton& skeleton) : skeleton_(skeleton), children_(skeleton.joint_count()) {
    for (std::size_t joint = 1; joint < skeleton.joint_count(); ++joint) {
      children_[static_cast<std::size_t>(skeleton.parents()[joint])].push_back(static_cast<int>(joint));
    }
  }

  std::string hierarchy() const {
    std::string out = "HIERARCHY\n";
    write_joint(out, 0, 0);
    return out;
  }

  // One line of channel values. `previous` holds the last frame's angles, radians, or nothing before
  // the first frame; it is updated.
  void append_frame(std::string& out, const Pose& pose, std::vector<glm::dvec3>& previous) const {
    const bool first = previous.empty();
    previous.resize(skeleton_.joint_count());
    const std::size_t start = out.size();
    append_vector(out, skeleton_.rest_offsets()[0] + pose.root_translation);
    for (std::size_t joint = 0; joint < skeleton_.joint_count(); ++joint) {
      glm::dvec3 euler = euler_from_rotation(pose.local_rotations[joint]);
      if (!first) {
        for (int axis = 0; axis < 3; ++axis) {
          const double last = previous[joint][axis];
          euler[axis] = last + std::remainder(euler[axis] - last, 2.0 * std::numbers::pi);
        }
      }
      previous[joint] = euler;
      append_vector(out, euler * (180.0 / std::numbers::pi));
    }
    out.erase(start, 1);  // the space before the first value
    out.append("\n");
  }

 private:
  void write_joint(std::string& out, int joint, int depth) const {
    const std::string indent(static_cast<std::size_t>(depth), '\t');
    const std::size_t index = static_cast<std::size_t>(joint);
    out.append(indent).append(joint == 0 ? "ROOT " : "JOINT ").append(skeleton_.joint_names()[index]).append("\n");
    out.append(indent).append("{\n");
    out.append(indent).append("\tOFFSET");
    append_vector(out, joint == 0 ? glm::dvec3(0.0) : skeleton_.rest_offsets()[index]);
    out.append("\n").append(indent).append(joint == 0 ? "\tCHANNELS 6 Xposition Yposition Zposition" : "\tCHANNELS 3");
    out.append(" Xrotation Yrotation Zrotation\n");
    for (int child : children_[index]) write_joint(out, child, depth + 1);
    if (children_[index].empty()) {
      out.append(indent).append("\tEnd Site\n").append(indent).append("\t{\n").append(indent).append("\t\tOFFSET");
      append_vector(out, end_site(joint));
      out.append("\n").append(indent).append("\t}\n");
    }
    out.append(indent).append("}\n");
  }

  glm::dvec3 end_site(int joint) const {
    const auto sites = skeleton_.sites();
    const auto site = std::find_if(sites.begin(), sites.end(), [joint](const Site& s) { return s.joint == joint; });
    if (site != sites.end() && glm::length(site->offset_local) > 0.0) return site->offset_local;
    return body_part_end(joint);
  }

  // Where the body part a leaf joint carries ends, from the joint's centre, by the part's length as a
  // fraction of body height (Winter, "Biomechanics and Motor Control of Human Movement", fig. 4.1):
  // a hand 0.108 on along the forearm, the head 0.1 up from the skull base, the toes 0.038 on forward
  // from the ball, a foot 0.11 forward from an ankle; any other leaf continues its bone by half.
  glm::dvec3 body_part_end(int joint) const {
    const std::string_view name = skeleton_.joint_names()[static_cast<std::size_t>(joint)];
    const glm::dvec3 bone = skeleton_.rest_offsets()[static_cast<std::size_t>(joint)];
    const double height = skeleton_.body_height();
    const auto along = [](const glm::dvec3& direction, double length) {
      const double norm = glm::length(direction);
      return norm > 0.0 ? direction * (length / norm) : glm::dvec3(0.0, length, 0.0);
    };
    const auto named = [&](std::initializer_list<std::string_view> parts) {
      return std::any_of(parts.begin(), parts.end(), [&](std::string_view part) { return name.ends_with(part); });
    };
    const glm::dvec3 forward(bone.x, 0.0, bone.z);
    if (named({"wrist", "radiocarpal"})) return along(bone, 0.108 * height);
    if (named({"skullbase"})) return {0.0, 0.1 * height, 0.0};
    if (named({"ankle", "talocrural"})) return along({0.0, 0.0, 1.0}, 0.11 * height);
    if (named({"midtarsal", "metatarsophalangeal", "talocalcaneonavicular"})) {
      return along(glm::length(forward) > 0.0 ? forward : glm::dvec3(0.0, 0.0, 1.0), 0.038 * height);
    }
    return along(bone, glm::length(bone) > 0.0 ? 0.5 * glm::length(bone) : 0.05 * height);
  }

  const Skeleton& skeleton_;
  std::vector<std::vector<int>> children_;
};

void check_writable(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time) {
  if (!std::isfinite(frame_time) || frame_time <= 0.0) {
    throw std::invalid_argument("write_bvh: the frame time must be finite and positive");
  }
  for (const std::string& name : skeleton.joint_names()) {
    if (name.find_first_of("\r\n") != std::string::npos || trim(name) != name) {
      throw std::invalid_argument(std::string("write_bvh: joint name ")
                                      .append(in_quotes(name))
                                      .append(" has a line break or whitespace at an end, which BVH cannot keep"));
    }
  }
  for (std::size_t frame = 0; frame < frames.size(); ++frame) {
    if (auto problem = validate_pose(skeleton, frames[frame])) {
      throw std::invalid_argument(
          std::string("write_bvh: frames[").append(std::to_string(frame)).append("]: ").append(*problem));
    }
  }
}

}  // namespace

bool is_bvh_text(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos) return false;
  text.remove_prefix(start);
  constexpr std::string_view keyword = "HIERARCHY";
  return text.starts_with(keyword) && (text.size() == keyword.size() || std::isspace(static_cast<unsigned char>(text[keyword.size()])));
}

Result<BvhAnimation, BvhError> read_bvh(std::string_view text, std::string_view source) {
  std::string label(source.empty() ? std::string_view("<input>") : source);
  if (text.size() > max_bvh_bytes) return too_large(label, text.size());
  BvhAnimation animation;
  Reader reader(text, std::move(label));
  if (auto e = reader.read(animation)) return *e;
  return animation;
}

Result<BvhAnimation, BvhError> read_bvh_file(const std::string& path) {
  std::error_code code;
  const auto size = std::filesystem::file_size(path, code);
  if (code) return BvhError{BvhErrorKind::io, std::string(path).append(": cannot read: ").append(code.message())};
  if (size > max_bvh_bytes) return too_large(path, size);
  std::ifstream file(path, std::ios::binary);
  std::string text(size, '\0');
  if (!file.read(text.data(), static_cast<std::streamsize>(size))) {
    return BvhError{BvhErrorKind::io, std::string(path).append(": cannot read")};
  }
  return read_bvh(text, path);
}

void write_bvh(std::ostream& out, const Skeleton& skeleton, std::span<const Pose> frames, double frame_time) {
  check_writable(skeleton, frames, frame_time);
  const Writer writer(skeleton);
  std::string text = writer.hierarchy();
  text.append("MOTION\nFrames: ").append(std::to_string(frames.size())).append("\nFrame Time: ");
  append_number(text, frame_time);
  out << text << '\n';
  std::vector<glm::dvec3> previous;
  for (const Pose& pose : frames) {
    text.clear();
    writer.append_frame(text, pose, previous);
    out << text;
  }
}

std::string write_bvh(const Skeleton& skeleton, std::span<const Pose> frames, double frame_time) {
  std::ostringstream out;
  write_bvh(out, skeleton, frames, frame_time);
  return std::move(out).str();
}

}  // namespace strider::motion

#pragma once
// JSON text written as it goes, for the replies whose cost matters (ik.solve, pose.fk): no value tree
// built and then printed. Numbers in the shortest form that reads back to the same double
// (std::to_chars), a whole number with ".0" as the tree's printer writes it; strings as that printer
// escapes them, bytes that are not UTF-8 replaced.

#include <cstdint>
#include <string>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "fields.h"

namespace strider::protocol {

class JsonText {
 public:
  explicit JsonText(std::string& out) : out_(out) {}

  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }
  // The name of the next member of the object being written.
  void key(std::string_view name);

  void number(double value);
  void boolean(bool value);
  void string(std::string_view text);
  void vector(const glm::dvec3& v);       // [x,y,z]
  void rotation(const glm::dquat& q);     // [w,x,y,z]

 private:
  void open(char bracket);
  void close(char bracket);
  void before_value();
  void append_string(std::string_view text);

  std::string& out_;
  std::uint64_t written_ = 0;  // bit d: the container at depth d has a value already
  int depth_ = 0;              // of the containers open, at most 64
  bool after_key_ = false;
};

}  // namespace strider::protocol

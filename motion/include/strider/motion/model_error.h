#pragma once
// The one error type of humanoid readers and of Skeleton::build.

#include <string>

namespace strider::motion {

enum class ModelErrorKind {
  io,                 // the file cannot be read
  too_large,          // input over the size limit
  malformed_xml,      // not well-formed XML
  unknown_element,    // an element or attribute the format does not have
  missing_attribute,  // a required attribute or element is absent
  bad_number,         // not a number, the wrong count of numbers, or not finite
  bad_limit,          // lower limit above upper limit, or conflicting limit forms
  bad_value,          // a number out of its domain, such as a negative mass
  empty_name,
  duplicate_name,
  too_many_joints,
  bad_structure,      // not exactly one root joint
};

struct ModelError {
  ModelErrorKind kind;
  std::string message;  // "source:line: <Element name="...">: what is wrong"
};

}  // namespace strider::motion

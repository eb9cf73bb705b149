#pragma once
// Motion documents: a KeyframedMotionSpec as JSON text, "strider-motion" version 1. The format is
// described in documents/MOTION_FORMAT.md.

#include <cstddef>
#include <string>
#include <string_view>

#include "strider/motion/keyframed_motion.h"
#include "strider/motion/result.h"
#include "strider/motion/skeleton.h"

namespace strider::documents {

inline constexpr std::size_t max_motion_document_bytes = 4u * 1024u * 1024u;

struct DocumentError {
  // The JSON path of the defect, e.g. "$.effectors.left_ankle.path.knots[3]"; "$" for the whole text.
  std::string path;
  std::string message;  // what was expected and what came
};

// Reads and checks a document for `skeleton`: malformed JSON (with its byte offset), more than
// max_motion_document_bytes, nesting deeper than the format's, duplicate or unknown fields, wrong
// types, missing fields, non-finite numbers, times not strictly increasing, non-unit quaternions,
// limbs or joints the skeleton lacks, and channels on joints an effector solves. A spec it returns
// builds (KeyframedMotion::build) for this skeleton.
motion::Result<motion::KeyframedMotionSpec, DocumentError> read_motion_document(std::string_view json_text,
                                                                              const motion::Skeleton& skeleton);

// The document of `spec`, every optional field written out; numbers read back to the same doubles, so
// reading it gives `spec` again.
std::string write_motion_document(const motion::KeyframedMotionSpec& spec);

}  // namespace strider::documents

#pragma once
// Reading H-Anim humanoids (ISO/IEC 19774-1) from X3D files in the XML encoding:
//
//   <X3D> <head> <meta name="creator" content="…"/>… </head>
//     <Scene> … [<Transform …>…] <HAnimHumanoid name="…" info='"authorName=…" …' [translation rotation
//                                                scale scaleOrientation center]>
//       <HAnimJoint containerField="skeleton" name="…" center="x y z" [llimit="x y z" ulimit="x y z"
//                   limitOrientation="x y z angle"]>
//         <HAnimSegment name="…" [mass="m"]> <HAnimSite name="…" translation="x y z"/>… </HAnimSegment>
//         <HAnimJoint …>…</HAnimJoint>…
//       </HAnimJoint>
//       <HAnimJoint USE="…" containerField="joints"/>…  (and segments, sites: references)
//     </HAnimHumanoid> …
//   </Scene> </X3D>
//
// or a document that is the <HAnimHumanoid> element alone. The scene holds exactly one humanoid,
// anywhere in its grouping nodes; a USE of it elsewhere is a reference.
//
// Frames and units. Joint centres and site translations are positions in the humanoid's
// coordinate system with the skeleton in its default pose (H-Anim's: +Y up, +Z forward, +X left):
// they are placed by the humanoid's translation, rotation, scale, scaleOrientation and center, and
// by those of enclosing Transform nodes, as X3D places a Transform's children; then `frame` maps the
// scene's axes and scale to the humanoid frame of skeleton.h. The file's own frame is H-Anim's, so
// FileFrame::hanim() is the frame to read it with unless it says otherwise. A joint's own rotation,
// translation and scale are a pose, not the skeleton: they are left out, with a note.
//
// Limits. llimit and ulimit are three angles each (radians, lower and upper, about the x, y and z
// axes of the joint's limit frame, which limitOrientation turns from the joint's frame); empty, they
// leave the joint free. They are taken exactly when every axis of the limit frame, once placed in
// the humanoid frame, lies along one of its axes to within 1e-6 (X3D's rotations are single
// precision): limitOrientation the identity or a whole signed-axis permutation, such as a half or
// quarter turn about an axis. Each range then goes to the axis its own lies along, negated where that
// axis is reversed, as FileFrame maps limits. Any other limit frame is refused (bad_limit): angles
// about turned axes are not ranges about the joint's own axes.
//
// Also read: segments (name, mass) and sites (name, their origin as position), each attached to the
// joint it hangs from; the humanoid's name, its reference point (its center, placed), and its author:
// the first "authorName=…" or "author=…" of its info strings, else the head's creator meta. Every
// other node (geometry, the skin, displacers, viewpoints, metadata, Scripts, ROUTEs, TimeSensors,
// interpolators, prototypes, …) is left out, each kind once in RawHumanoid::notes, such as
// "BoxMan.x3d: ignored 22 Shape nodes (geometry)".
//
// Errors name the file, line and element: not well-formed XML, a top-level element other than
// <X3D> or <HAnimHumanoid>, no humanoid or two, non-numbers, wrong counts of numbers, a scale that is
// not positive, an empty or duplicate name (joints, segments and sites share one namespace, as in
// Skeleton::build), a USE of an undefined DEF or of a node of another kind, and a USE inside the
// skeleton (a joint, segment or site has one place in it).

#include <string>
#include <string_view>

#include "strider/motion/humanoid_xml.h"
#include "strider/motion/model_error.h"
#include "strider/motion/raw_humanoid.h"
#include "strider/motion/result.h"

namespace strider::motion {

// Reads X3D text of at most max_humanoid_bytes. `source` names the input in errors and notes.
Result<RawHumanoid, ModelError> read_hanim_x3d(std::string_view text, std::string_view source,
                                               const FileFrame& frame);

// Reads a file: the size limit is checked before the file is read.
Result<RawHumanoid, ModelError> read_hanim_x3d_file(const std::string& path, const FileFrame& frame);

}  // namespace strider::motion

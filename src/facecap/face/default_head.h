#pragma once

// facecap's own default head (issue 3): a closed triangle mesh generated from a parametric head,
// so that no third-party mesh is needed. A superellipsoid-like skull whose horizontal sections
// narrow toward the jaw carries profile features (brow ridge, eye sockets, nose, philtrum, lips,
// mentolabial fold, chin, cheekbones, nasolabial folds) as offsets along z. Eyes and mouth are
// real openings: each eye is a slit opened into an almond whose lid margins lie on a sphere
// around the eyeball centre and whose inside is closed by the eyeball; the mouth is a slit
// between the lips, closed inside by a pocket, so the jaw can drop the lower lip. The shape
// constants below are the ones the default rig (data/faces/default/rig.yaml) is written for.

#include <Eigen/Core>

#include "facecap/face/mesh.h"
#include "facecap/face/muscle_rig.h"

namespace facecap {

struct DefaultHeadShape {
  static constexpr double kEyeCenterX = 32.0;  // Eyeball centres at (+-32, 0, 66) mm.
  static constexpr double kEyeCenterY = 0.0;
  static constexpr double kEyeCenterZ = 66.0;
  static constexpr double kEyeballRadius = 12.5;
  static constexpr double kLidRadius = 14.0;         // Lid margins lie on this sphere.
  static constexpr double kEyeHalfWidth = 12.5;      // Canthi at x_eye = +-12.5 mm.
  static constexpr double kUpperMarginAngle = 0.42;  // rad above the eye's forward axis.
  static constexpr double kLowerMarginAngle = 0.30;  // rad below it.
  static constexpr double kLipLineY = -68.0;         // The mouth slit (the rig's lip_line_y_mm).
  static constexpr double kLipGap = 1.0;             // Lips parted by 1 mm in neutral.
  static constexpr double kMouthHalfWidth = 24.0;    // Mouth corners at x = +-24 mm.
};

// The default head's neutral mesh in the face frame: closed, consistently oriented, about
// 27k triangles, 150 mm wide and 234 mm chin to crown.
Mesh MakeDefaultHeadMesh();

}  // namespace facecap

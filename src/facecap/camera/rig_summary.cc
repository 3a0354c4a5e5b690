#include "facecap/camera/rig_summary.h"

#include <cstdio>

namespace facecap {

void PrintRigSummary(const Rig& rig, const std::string& source, std::ostream& out) {
  char line[256];
  out << source << ": " << rig.size() << " cameras\n";
  for (int i = 0; i < rig.size(); ++i) {
    const Camera& camera = rig.cameras[i];
    const Distortion& d = camera.distortion;
    std::snprintf(line, sizeof(line),
                  "  %d %-8s %dx%d  f=(%.2f, %.2f) px  c=(%.2f, %.2f) px  "
                  "dist=(%.4g %.4g %.4g %.4g %.4g)\n",
                  i, camera.name.c_str(), camera.image_width, camera.image_height, camera.fx,
                  camera.fy, camera.cx, camera.cy, d.k1, d.k2, d.p1, d.p2, d.k3);
    out << line;
  }
  out << "pairs:\n";
  for (int i = 0; i < rig.size(); ++i) {
    for (int j = i + 1; j < rig.size(); ++j) {
      std::snprintf(line, sizeof(line), "  %s-%s  baseline %.2f mm  axis angle %.2f deg\n",
                    rig.cameras[i].name.c_str(), rig.cameras[j].name.c_str(), rig.BaselineMm(i, j),
                    rig.AxisAngleDeg(i, j));
      out << line;
    }
  }
}

}  // namespace facecap

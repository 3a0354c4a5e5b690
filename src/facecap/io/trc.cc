#include "facecap/io/trc.h"

#include <cstdio>
#include <ostream>

#include "facecap/util/atomic_file.h"

namespace facecap {

void WriteTrc(const MarkerTrajectories& trajectories, const std::filesystem::path& path) {
  trajectories.Check(path.string());
  WriteFileAtomically(path, [&](std::ostream& out) {
    const int frames = trajectories.frame_count();
    const int markers = trajectories.marker_count();
    char number[64];
    std::snprintf(number, sizeof(number), "%.6g", trajectories.rate_hz);
    const std::string rate = number;
    out << "PathFileType\t4\t(X/Y/Z)\t" << path.filename().string() << "\n";
    out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
           "OrigDataStartFrame\tOrigNumFrames\n";
    out << rate << '\t' << rate << '\t' << frames << '\t' << markers << "\tmm\t" << rate << "\t1\t"
        << frames << "\n";
    out << "Frame#\tTime";
    for (const std::string& label : trajectories.labels) out << '\t' << label << "\t\t";
    out << "\n\t";
    for (int marker = 1; marker <= markers; ++marker) {
      out << "\tX" << marker << "\tY" << marker << "\tZ" << marker;
    }
    out << "\n\n";
    for (int frame = 0; frame < frames; ++frame) {
      std::snprintf(number, sizeof(number), "%.6f", frame / trajectories.rate_hz);
      out << frame + 1 << '\t' << number;
      for (const MarkerSample& sample : trajectories.samples[frame]) {
        if (!sample.valid) {
          out << "\t\t\t";
          continue;
        }
        std::snprintf(number, sizeof(number), "\t%.5f\t%.5f\t%.5f", sample.position_mm.x(),
                      sample.position_mm.y(), sample.position_mm.z());
        out << number;
      }
      out << '\n';
    }
  });
}

}  // namespace facecap

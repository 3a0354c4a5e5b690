#include "facecap/face/default_head.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

namespace facecap {

namespace {

using S = DefaultHeadShape;

constexpr int kColumns = 120;  // Around the head; denser on the face.
constexpr int kRows = 110;     // Pole to pole; denser between brows and chin.
constexpr double kCrownY = 118.0;
constexpr double kChinY = -116.0;
constexpr double kSectionExponent = 2.3;  // > 2 flattens the face and the sides a little.
constexpr double kEyeWarpReach = 16.0;    // mm above and below an eye slit that open with it.
constexpr int kEyeballRows = 5;

double Gauss(double d, double sigma) { return std::exp(-0.5 * d * d / (sigma * sigma)); }

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Signed power keeps the superellipse's quadrant.
double SignedPow(double v, double p) { return std::copysign(std::pow(std::abs(v), p), v); }

// Half-width, front depth and back depth of the horizontal section at height y (mm).
double HalfWidth(double y) {
  if (y >= 0.0) return 75.0 * std::pow(1.0 - std::pow(y / kCrownY, 2.2), 1.0 / 2.2);
  const double t = y / kChinY;
  return 75.0 * std::sqrt(std::max(0.0, 1.0 - std::pow(t, 2.6))) * (1.0 - 0.3 * std::pow(t, 1.5));
}
double FrontDepth(double y) {
  if (y >= 0.0) return 90.0 * std::pow(1.0 - std::pow(y / kCrownY, 2.6), 1.0 / 2.6);
  const double t = y / kChinY;
  return 90.0 * std::pow(std::max(0.0, 1.0 - std::pow(t, 5.0)), 0.2) * (1.0 - 0.12 * t);
}
double BackDepth(double y) {
  if (y >= 0.0) return 100.0 * std::sqrt(std::max(0.0, 1.0 - std::pow(y / kCrownY, 2.0)));
  const double t = y / kChinY;  // The skull's base curves in toward the neck.
  return 100.0 * std::sqrt(std::max(0.0, 1.0 - std::pow(t, 1.5)));
}

// The face's relief as an offset along z at (x, y) of the face plane, mm.
double FaceRelief(double x, double y) {
  const double ax = std::abs(x);
  double d = 0.0;
  d += 6.0 * Gauss(y - 21.0, 6.0) * Gauss(ax - 24.0, 22.0);            // Brow ridge.
  d -= 9.0 * Gauss(ax - S::kEyeCenterX, 13.0) * Gauss(y - 3.0, 10.0);  // Eye sockets.
  d += 6.0 * Gauss(ax - 46.0, 11.0) * Gauss(y + 22.0, 10.0);           // Cheekbones.
  d -= 3.0 * Gauss(ax - 63.0, 8.0) * Gauss(y - 18.0, 14.0);            // Temples.
  // Nose: a ridge whose height and width grow from the root to the tip, then the columella.
  {
    constexpr double kY[] = {14.0, 4.0, -10.0, -26.0, -39.0, -44.0, -49.0, -54.0};
    constexpr double kH[] = {0.0, 5.0, 9.0, 15.0, 22.0, 21.0, 12.0, 0.0};
    constexpr double kW[] = {6.0, 5.5, 6.0, 7.0, 8.5, 9.0, 8.0, 7.0};
    for (int k = 0; k + 1 < 8; ++k) {
      if (y <= kY[k] && y > kY[k + 1]) {
        const double t = (kY[k] - y) / (kY[k] - kY[k + 1]);
        const double s = t * t * (3.0 - 2.0 * t);
        const double height = kH[k] + s * (kH[k + 1] - kH[k]);
        const double width = kW[k] + s * (kW[k + 1] - kW[k]);
        d += height * Gauss(x, width);
      }
    }
    d += 3.0 * Gauss(x, 6.0) * Gauss(y + 40.0, 5.0);          // Tip.
    d += 6.0 * Gauss(ax - 13.0, 4.5) * Gauss(y + 46.0, 4.5);  // Alae.
  }
  // Mouth: the dental arch under the lips, the philtrum, two lips with a valley at the slit.
  const double lip_line = S::kLipLineY;
  d += 8.0 * Gauss(ax, 20.0) * Gauss(y - lip_line, 15.0);
  d -= 1.0 * Gauss(x, 2.5) * Gauss(y - lip_line - 9.0, 4.0);
  const double upper_env = ax < 27.0 ? std::pow(1.0 - std::pow(ax / 27.0, 2.0), 1.5) : 0.0;
  const double lower_env = ax < 25.0 ? std::pow(1.0 - std::pow(ax / 25.0, 2.0), 1.2) : 0.0;
  d += 7.0 * Gauss(y - lip_line - 3.2, 2.8) * upper_env;
  d += 8.0 * Gauss(y - lip_line + 4.5, 3.5) * lower_env;
  d -= 2.5 * Gauss(y - lip_line, 1.0) * upper_env;
  d -= 2.5 * Gauss(y + 84.0, 4.0) * Gauss(ax, 18.0);    // Mentolabial fold.
  d += 11.0 * Gauss(ax, 15.0) * Gauss(y + 102.0, 8.0);  // Chin.
  // Nasolabial folds: a crease from beside the ala to beside the mouth corner, cheek above it.
  {
    const Eigen::Vector2d a(17.0, -47.0), b(31.0, -76.0);
    const Eigen::Vector2d p(ax, y);
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * (b - a);
    const double side = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();  // > 0: medial.
    const double dist = (p - q).norm();
    const double along = std::sin(M_PI * t);
    d -= 1.2 * along * Gauss(dist, 2.0);
    if (side < 0.0) d += 2.0 * along * Gauss(dist - 5.0, 4.0);
  }
  return d;
}

// Eye-local quantities for the eye on side `s` (+1 subject's left, -1 right).
double EyeCenterX(int s) { return s * S::kEyeCenterX; }

double MarginHeight(double x_in_eye, bool upper) {
  const double rho2 = S::kLidRadius * S::kLidRadius - x_in_eye * x_in_eye;
  if (rho2 <= 0.0) return 0.0;
  const double angle = LidMarginAngle(upper ? S::kUpperMarginAngle : S::kLowerMarginAngle,
                                      S::kEyeHalfWidth, x_in_eye);
  return std::sqrt(rho2) * std::sin(angle);
}

struct Section {
  double sin_part;  // Superellipse factors of the longitude.
  double cos_part;
  double front;  // Weight of the face relief: 1 on the face, 0 from the sides back.
};

Section SectionAt(double theta) {
  const double p = 2.0 / kSectionExponent;
  return {SignedPow(std::sin(theta), p), SignedPow(std::cos(theta), p),
          SmoothStep(0.0, 0.55, std::cos(theta))};
}

// A skin point at longitude theta and height y (mm), with eye sockets shaped around the lids.
Eigen::Vector3d SkinPoint(double theta, double y) {
  const Section section = SectionAt(theta);
  const double x = HalfWidth(y) * section.sin_part;
  double z = (section.cos_part >= 0.0 ? FrontDepth(y) : BackDepth(y)) * section.cos_part;
  z += section.front * FaceRelief(x, y);
  if (section.cos_part <= 0.0) return {x, y, z};
  for (int s : {-1, 1}) {
    const double x_in_eye = x - EyeCenterX(s);
    const double r = std::hypot(x_in_eye, y - S::kEyeCenterY);
    const double w = 1.0 - SmoothStep(10.5, 13.8, r);
    if (w > 0.0) {
      const double lid_z =
          S::kEyeCenterZ + std::sqrt(std::max(0.0, S::kLidRadius * S::kLidRadius - r * r));
      z = (1.0 - w) * z + w * lid_z;
    }
  }
  return {x, y, z};
}

// Opens the eye slits: heights near an eye move away from the slit (y = 0) by the margin height,
// fading to nothing kEyeWarpReach away; monotone, so rows keep their order.
double EyeWarp(double theta, double x, double y) {
  if (std::cos(theta) <= 0.0) return y;
  for (int s : {-1, 1}) {
    const double x_in_eye = x - EyeCenterX(s);
    if (std::abs(x_in_eye) >= S::kEyeHalfWidth) continue;
    if (y > 0.0 && y < kEyeWarpReach) {
      const double f = 1.0 - y / kEyeWarpReach;
      return y + MarginHeight(x_in_eye, true) * f * f;
    }
    if (y < 0.0 && y > -kEyeWarpReach) {
      const double f = 1.0 + y / kEyeWarpReach;
      return y - MarginHeight(x_in_eye, false) * f * f;
    }
  }
  return y;
}

// Node positions of a [0, 1] parameter with the given relative density, by inverting its
// cumulative integral.
std::vector<double> Spacing(int intervals, double (*density)(double)) {
  constexpr int kSteps = 20000;
  std::vector<double> cumulative(kSteps + 1, 0.0);
  for (int k = 0; k < kSteps; ++k) {
    cumulative[k + 1] = cumulative[k] + density((k + 0.5) / kSteps) / kSteps;
  }
  std::vector<double> nodes(intervals + 1);
  int k = 0;
  for (int n = 0; n <= intervals; ++n) {
    const double target = cumulative[kSteps] * n / intervals;
    while (k < kSteps && cumulative[k + 1] < target) ++k;
    const double span = cumulative[k + 1] - cumulative[k];
    nodes[n] = (k + (span > 0.0 ? (target - cumulative[k]) / span : 0.0)) / kSteps;
  }
  nodes.front() = 0.0;
  nodes.back() = 1.0;
  return nodes;
}

// Latitudes from -pi/2 to pi/2 (parameter v in [0, 1]), dense from the brows to the chin.
double LatitudeDensity(double v) {
  const double phi = M_PI * (v - 0.5);
  return 1.0 + 2.2 * Gauss(phi + 0.4, 0.45);
}
// Longitudes from 0 to pi (parameter u in [0, 1]) for one half, dense on the face.
double LongitudeDensity(double u) { return 1.0 + 2.6 * Gauss(M_PI * u, 0.75); }

double YOfLatitude(double phi) { return std::sin(phi) * (phi >= 0.0 ? kCrownY : -kChinY); }

// Moves the node nearest `target` onto it.
void Snap(std::vector<double>& nodes, double target) {
  auto nearest = std::min_element(nodes.begin(), nodes.end(), [&](double a, double b) {
    return std::abs(a - target) < std::abs(b - target);
  });
  *nearest = target;
}

// Longitude at which the section at height y reaches x (x >= 0).
double LongitudeOfX(double x, double y) {
  return std::asin(std::pow(x / HalfWidth(y), kSectionExponent / 2.0));
}

class Builder {
 public:
  Builder() {
    // Rows: latitudes with the eye slit at y = 0 and the mouth slit at the lip line exactly.
    const std::vector<double> v = Spacing(kRows, LatitudeDensity);
    latitudes_.resize(kRows + 1);
    for (int j = 0; j <= kRows; ++j) latitudes_[j] = M_PI * (v[j] - 0.5);
    Snap(latitudes_, 0.0);
    Snap(latitudes_, -std::asin(S::kLipLineY / kChinY));
    eye_row_ = RowOf(0.0);
    mouth_row_ = RowOf(-std::asin(S::kLipLineY / kChinY));

    // Columns: symmetric about theta = 0 (column 0), canthi and mouth corners on columns.
    const std::vector<double> u = Spacing(kColumns / 2, LongitudeDensity);
    std::vector<double> half(u.size());
    for (size_t i = 0; i < u.size(); ++i) half[i] = M_PI * u[i];
    Snap(half, LongitudeOfX(S::kEyeCenterX - S::kEyeHalfWidth, 0.0));
    Snap(half, LongitudeOfX(S::kEyeCenterX + S::kEyeHalfWidth, 0.0));
    Snap(half, LongitudeOfX(S::kMouthHalfWidth, S::kLipLineY));
    longitudes_.resize(kColumns);
    for (int i = 0; i <= kColumns / 2; ++i) longitudes_[i] = half[i];
    for (int i = 1; i < kColumns / 2; ++i) longitudes_[kColumns - i] = -half[i];
  }

  Mesh Build() {
    bottom_ = Add({0.0, kChinY, 0.0});
    grid_.assign(kRows + 1, std::vector<int>(kColumns, -1));
    for (int j = 1; j < kRows; ++j) {
      const double y = YOfLatitude(latitudes_[j]);
      for (int i = 0; i < kColumns; ++i) {
        const double theta = longitudes_[i];
        const double x = HalfWidth(y) * SectionAt(theta).sin_part;
        grid_[j][i] = Add(SkinPoint(theta, EyeWarp(theta, x, y)));
      }
    }
    top_ = Add({0.0, kCrownY, 0.0});

    for (int s : {-1, 1}) OpenEye(s);
    OpenMouth();
    Skin();
    for (const auto& pocket : eyes_) CloseEye(pocket);
    CloseMouth();
    return std::move(mesh_);
  }

 private:
  struct Slit {
    int row;
    std::vector<int> columns;  // Increasing x; the first and last are the corners.
    std::vector<int> upper;    // Vertex per column, corners shared with lower.
    std::vector<int> lower;
    int side = 0;
  };

  int Add(const Eigen::Vector3d& p) {
    mesh_.vertices.push_back(p);
    return static_cast<int>(mesh_.vertices.size()) - 1;
  }

  int RowOf(double latitude) const {
    return static_cast<int>(std::find(latitudes_.begin(), latitudes_.end(), latitude) -
                            latitudes_.begin());
  }

  // Columns from the one at x0 to the one at x1 (x0 < x1) on `row`, in increasing x.
  std::vector<int> ColumnsBetween(int row, double x0, double x1) const {
    const double y = YOfLatitude(latitudes_[row]);
    std::vector<std::pair<double, int>> found;
    for (int i = 0; i < kColumns; ++i) {
      if (std::cos(longitudes_[i]) <= 0.0) continue;
      const double x = HalfWidth(y) * SectionAt(longitudes_[i]).sin_part;
      if (x >= x0 - 1e-6 && x <= x1 + 1e-6) found.emplace_back(x, i);
    }
    std::sort(found.begin(), found.end());
    std::vector<int> columns;
    for (const auto& f : found) columns.push_back(f.second);
    return columns;
  }

  Slit MakeSlit(int row, double x0, double x1) {
    Slit slit;
    slit.row = row;
    slit.columns = ColumnsBetween(row, x0, x1);
    for (int i : slit.columns) slit.upper.push_back(grid_[row][i]);
    slit.lower = slit.upper;
    for (size_t k = 1; k + 1 < slit.columns.size(); ++k) {
      slit.lower[k] = Add(mesh_.vertices[slit.upper[k]]);
      lower_copy_[{row, slit.columns[k]}] = slit.lower[k];
    }
    return slit;
  }

  // Places the lid margins of the eye on side s on the lid sphere.
  void OpenEye(int s) {
    const double cx = EyeCenterX(s);
    Slit slit = MakeSlit(eye_row_, cx - S::kEyeHalfWidth, cx + S::kEyeHalfWidth);
    slit.side = s;
    const Eigen::Vector3d center(cx, S::kEyeCenterY, S::kEyeCenterZ);
    for (size_t k = 0; k < slit.columns.size(); ++k) {
      const double x_in_eye =
          std::clamp(mesh_.vertices[slit.upper[k]].x() - cx, -S::kEyeHalfWidth, S::kEyeHalfWidth);
      const double rho = std::sqrt(S::kLidRadius * S::kLidRadius - x_in_eye * x_in_eye);
      for (bool upper : {true, false}) {
        const double angle = (upper ? 1.0 : -1.0) *
                             LidMarginAngle(upper ? S::kUpperMarginAngle : S::kLowerMarginAngle,
                                            S::kEyeHalfWidth, x_in_eye);
        mesh_.vertices[upper ? slit.upper[k] : slit.lower[k]] =
            center + Eigen::Vector3d(x_in_eye, rho * std::sin(angle), rho * std::cos(angle));
      }
    }
    eyes_.push_back(slit);
  }

  // Parts the lips by kLipGap (the corners stay shared).
  void OpenMouth() {
    mouth_ = MakeSlit(mouth_row_, -S::kMouthHalfWidth, S::kMouthHalfWidth);
    for (size_t k = 0; k < mouth_.columns.size(); ++k) {
      const double theta = longitudes_[mouth_.columns[k]];
      const bool corner = k == 0 || k + 1 == mouth_.columns.size();
      const double half_gap = corner ? 0.0 : 0.5 * S::kLipGap;
      mesh_.vertices[mouth_.upper[k]] = SkinPoint(theta, S::kLipLineY + half_gap);
      mesh_.vertices[mouth_.lower[k]] = SkinPoint(theta, S::kLipLineY - half_gap);
    }
  }

  void Triangle(int a, int b, int c) { mesh_.triangles.emplace_back(a, b, c); }
  void Quad(int a, int b, int c, int d) {  // Counter-clockwise a, b, c, d.
    Triangle(a, b, c);
    Triangle(a, c, d);
  }

  // The skin: quads between rows, fans at the poles. A quad below a slit takes the slit's lower
  // copy of its top vertices.
  void Skin() {
    auto top_of_quad = [&](int j, int i) {
      const auto copy = lower_copy_.find({j, i});
      return copy != lower_copy_.end() ? copy->second : grid_[j][i];
    };
    for (int i = 0; i < kColumns; ++i) {
      const int next = (i + 1) % kColumns;
      Triangle(bottom_, top_of_quad(1, next), top_of_quad(1, i));
      for (int j = 1; j + 1 < kRows; ++j) {
        Quad(grid_[j][i], grid_[j][next], top_of_quad(j + 1, next), top_of_quad(j + 1, i));
      }
      Triangle(grid_[kRows - 1][i], grid_[kRows - 1][next], top_);
    }
  }

  // The slit as one closed loop: upper margin left to right, lower margin right to left.
  static std::vector<int> Loop(const Slit& slit) {
    std::vector<int> loop = slit.upper;
    for (size_t k = slit.lower.size() - 2; k >= 1; --k) loop.push_back(slit.lower[k]);
    return loop;
  }

  // A strip between an outer loop and an inner loop of the same length, oriented so that the
  // outer loop's edges run opposite to the skin's.
  void Strip(const std::vector<int>& outer, const std::vector<int>& inner) {
    const size_t n = outer.size();
    for (size_t k = 0; k < n; ++k) {
      const size_t next = (k + 1) % n;
      Triangle(outer[next], outer[k], inner[k]);
      Triangle(outer[next], inner[k], inner[next]);
    }
  }

  // Closes an eye: the lid margins roll in onto the eyeball, whose exposed part spans the
  // opening in kEyeballRows rows on the eyeball sphere. Points keep their lateral offset and
  // their angle about the eye's x axis, the coordinates the eyelid model works in.
  void CloseEye(const Slit& slit) {
    const Eigen::Vector3d center(EyeCenterX(slit.side), S::kEyeCenterY, S::kEyeCenterZ);
    auto on_eyeball = [&](double x_in_eye, double angle, double radius) {
      const double rho = std::sqrt(radius * radius - x_in_eye * x_in_eye);
      return Add(center + Eigen::Vector3d(x_in_eye, rho * std::sin(angle), rho * std::cos(angle)));
    };
    auto eye_coordinates = [&](int v) {
      const Eigen::Vector3d q = mesh_.vertices[v] - center;
      return std::pair<double, double>(q.x(), std::atan2(q.y(), q.z()));
    };
    const std::vector<int> outer = Loop(slit);
    std::vector<int> inner;
    for (int v : outer) {
      const auto [x_in_eye, angle] = eye_coordinates(v);
      inner.push_back(on_eyeball(x_in_eye, angle, S::kEyeballRadius));
    }
    Strip(outer, inner);

    const size_t n = slit.columns.size();
    // rows[r][k]: cap vertex of row r (0 = under the upper lid) at interior column k.
    std::vector<std::vector<int>> rows(kEyeballRows + 1, std::vector<int>(n, -1));
    for (size_t k = 1; k + 1 < n; ++k) {
      rows[0][k] = inner[k];
      rows[kEyeballRows][k] = inner[outer.size() - k];
      const auto [x_in_eye, up] = eye_coordinates(rows[0][k]);
      const double down = eye_coordinates(rows[kEyeballRows][k]).second;
      for (int r = 1; r < kEyeballRows; ++r) {
        const double t = static_cast<double>(r) / kEyeballRows;
        rows[r][k] = on_eyeball(x_in_eye, up + t * (down - up), S::kEyeballRadius);
      }
    }
    const int left_corner = inner[0];
    const int right_corner = inner[n - 1];
    for (int r = 0; r < kEyeballRows; ++r) {
      for (size_t k = 1; k + 2 < n; ++k) {
        Quad(rows[r + 1][k], rows[r + 1][k + 1], rows[r][k + 1], rows[r][k]);
      }
      Triangle(left_corner, rows[r + 1][1], rows[r][1]);
      Triangle(right_corner, rows[r][n - 2], rows[r + 1][n - 2]);
    }
  }

  // Closes the mouth with a pocket behind the lips: rings that open up and down and go back,
  // then a fan.
  void CloseMouth() {
    std::vector<int> outer = Loop(mouth_);
    const size_t n_upper = mouth_.upper.size();
    struct Ring {
      double shrink, spread, depth;
    };
    constexpr Ring kRings[] = {{0.97, 1.5, 3.0}, {0.9, 5.0, 9.0}, {0.75, 8.0, 18.0}};
    double deepest_z = 0.0;
    for (const Ring& ring : kRings) {
      std::vector<int> inner;
      for (size_t k = 0; k < outer.size(); ++k) {
        const Eigen::Vector3d& lip = mesh_.vertices[Loop(mouth_)[k]];
        const bool corner = k == 0 || k == n_upper - 1;
        const double dir = corner ? 0.0 : (k < n_upper ? 1.0 : -1.0);
        const Eigen::Vector3d p(lip.x() * ring.shrink, S::kLipLineY + dir * ring.spread,
                                lip.z() - ring.depth);
        inner.push_back(Add(p));
        deepest_z = p.z();
      }
      Strip(outer, inner);
      outer = inner;
    }
    const int back = Add({0.0, S::kLipLineY, deepest_z - 8.0});
    for (size_t k = 0; k < outer.size(); ++k) {
      Triangle(outer[(k + 1) % outer.size()], outer[k], back);
    }
  }

  Mesh mesh_;
  std::vector<double> latitudes_;   // Row j's latitude; rows 0 and kRows are the poles.
  std::vector<double> longitudes_;  // Column i's longitude, 0 through the nose.
  std::vector<std::vector<int>> grid_;
  std::map<std::pair<int, int>, int> lower_copy_;  // (row, column) -> slit's lower vertex.
  int eye_row_ = 0;
  int mouth_row_ = 0;
  int top_ = -1;
  int bottom_ = -1;
  std::vector<Slit> eyes_;
  Slit mouth_;
};

}  // namespace

Mesh MakeDefaultHeadMesh() { return Builder().Build(); }

}  // namespace facecap

#pragma once
// Muscle paths of gait10dof18musc, scaled to the rider: path points on pelvis, femur,
// tibia and calcaneus -> muscle-tendon length and moment arms about hip and knee.
// Frames and joint-angle signs: RIG.md. Path simplifications: MUSCLE_PATHS.md.
#include <array>
#include <string>
#include <vector>

#include "model/hill_muscle.h"

namespace fes::model {

enum class Side { right = 0, left = 1 };
enum class Segment { pelvis, femur, tibia, calcn };

// The 9 muscles of one leg, in gait10dof18musc order.
enum class MuscleId {
  hamstrings = 0,
  bifemsh,
  glut_max,
  iliopsoas,
  rect_fem,
  vasti,
  gastroc,
  soleus,
  tib_ant
};
inline constexpr int kMusclesPerLeg = 9;
const char* toString(MuscleId id);

// Cubic spline of the knee angle with the coefficients of OpenSim's SimmSpline (Forsythe-
// Malcolm-Moler: end third derivatives from divided differences; linear extrapolation
// outside the knots). value = y[k] + dx (b[k] + dx (c[k] + dx d[k])), dx = q - x[k].
struct KneeSpline {
  static constexpr int kMaxKnots = 17;
  int n = 0;
  std::array<double, kMaxKnots> x{}, y{}, b{}, c{}, d{};
};

// Value and slope d/dq of the spline at q. No allocation.
double evaluateSpline(const KneeSpline& spline, double q, double* slope);

// Position of an OpenSim MovingPathPoint (tibia frame) as a function of the knee angle:
// (x(q), y(q)), scaled by k_s; z is constant (PathPoint::z). OpenSim's tibia also
// translates relative to the femur, by (tx(q), ty(q)) in the femur frame; the pin knee
// sits at (0, knee_y). If tx, ty are set the point keeps OpenSim's position relative to
// the femur: it is shifted by R(-q) (t(q) - (0, knee_y)), scaled by k_t.
struct KneeCurve {
  KneeSpline x, y;
  const KneeSpline* tx = nullptr;
  const KneeSpline* ty = nullptr;
  double knee_y = 0.0;
};

struct PathPoint {
  Segment segment = Segment::pelvis;
  double x = 0, y = 0, z = 0;  // in the segment frame, already scaled
  // Moving point (tibia only): if set, (x, y) follow the curve with the knee angle; x, y
  // above then hold the position at knee 0, for inspection only.
  const KneeCurve* curve = nullptr;
};

// A wrapping cylinder with its axis along z (parallel to the hip and knee axes), fixed to
// a segment. The path between points[after_point] and points[after_point + 1] wraps over
// it when the straight line would cut it, on the side given by the wrapping direction
// (like an OpenSim WrapCylinder restricted to one side). The length stays C1 when the
// path starts or stops touching it, unlike a ConditionalPathPoint. Wraps are < 180 deg.
struct WrapCylinder {
  Segment segment = Segment::femur;
  double x = 0, y = 0;    // centre in the segment frame, already scaled
  double radius_m = 0.0;  // 0: no wrapping surface
  int after_point = 0;
  bool clockwise = true;  // travel around the axis seen from +z (both legs: planar geometry)
};

struct MusclePath {
  std::string name;  // e.g. "vasti_r"
  MuscleId id = MuscleId::vasti;
  Side side = Side::right;
  std::vector<PathPoint> points;
  MuscleParameters parameters;  // lengths scaled consistently with the path
  WrapCylinder wrap;            // at most one per muscle
  // A true muscle's moment arms against the model's (a virtual rider's structural gap,
  // fes::MuscleStructure): evaluatePath returns every moment arm times moment_arm_scale and
  // the length's change from reference_length_m (its length at the reference posture) times
  // it too, so r = -dL/dq still holds. 1: the model's path, exactly (nothing is computed).
  double moment_arm_scale = 1.0;
  double reference_length_m = 0.0;
};

struct MuscleGeometry {
  double length_m = 0.0;           // muscle-tendon length
  double moment_arm_hip_m = 0.0;   // r = -dL/dq_hip   (positive: flexes the hip)
  double moment_arm_knee_m = 0.0;  // r = -dL/dq_knee  (OpenSim knee sign: positive extends)
};

struct LegScale {
  double thigh_m = 0.3966;  // nominal gait10dof18musc values give scale 1
  double shank_m = 0.43;
};

// The 9 muscles of one leg, path points and parameters scaled for `scale`.
std::vector<MusclePath> buildLegMuscles(Side side, const LegScale& scale);

// Length and analytic moment arms at hip angle q_hip and knee angle q_knee (OpenSim
// signs: hip flexion positive, knee flexion negative), with the path's moment-arm scale.
// Allocation-free. `scale` must be the one the path was built with (it places the knee,
// the calcaneus and the moving points).
MuscleGeometry evaluatePath(const MusclePath& path, double q_hip_rad, double q_knee_rad,
                            const LegScale& scale);

}  // namespace fes::model

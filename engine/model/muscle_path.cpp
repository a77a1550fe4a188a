#include "model/muscle_path.h"

#include <cmath>
#include <utility>

#include "model/gait10dof18musc_parameters.h"

namespace fes::model {

namespace g = gait10dof18musc;

const char* toString(MuscleId id) {
  switch (id) {
    case MuscleId::hamstrings:
      return "hamstrings";
    case MuscleId::bifemsh:
      return "bifemsh";
    case MuscleId::glut_max:
      return "glut_max";
    case MuscleId::iliopsoas:
      return "iliopsoas";
    case MuscleId::rect_fem:
      return "rect_fem";
    case MuscleId::vasti:
      return "vasti";
    case MuscleId::gastroc:
      return "gastroc";
    case MuscleId::soleus:
      return "soleus";
    case MuscleId::tib_ant:
      return "tib_ant";
  }
  return "unknown";
}

double evaluateSpline(const KneeSpline& s, double q, double* slope) {
  const int last = s.n - 1;
  // Outside the knots OpenSim extrapolates linearly with the end slope.
  if (q <= s.x[0]) {
    *slope = s.b[0];
    return s.y[0] + (q - s.x[0]) * s.b[0];
  }
  if (q >= s.x[last]) {
    *slope = s.b[last];
    return s.y[last] + (q - s.x[last]) * s.b[last];
  }
  int lo = 0;
  int hi = last;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (q < s.x[mid]) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  const double dx = q - s.x[lo];
  *slope = s.b[lo] + dx * (2.0 * s.c[lo] + 3.0 * dx * s.d[lo]);
  return s.y[lo] + dx * (s.b[lo] + dx * (s.c[lo] + dx * s.d[lo]));
}

namespace {

struct CurvePoint {
  double a, b;    // position in the tibia frame
  double da, db;  // d/dq_knee
};

CurvePoint evaluateCurve(const KneeCurve& curve, double q, double cq, double sq, double k_t,
                         double k_s) {
  CurvePoint p{};
  p.a = k_s * evaluateSpline(curve.x, q, &p.da);
  p.b = k_s * evaluateSpline(curve.y, q, &p.db);
  p.da *= k_s;
  p.db *= k_s;
  if (curve.tx != nullptr && curve.ty != nullptr) {
    // Shift u = R(-q) t, t = k_t (tx(q), ty(q) - knee_y): OpenSim's tibia offset from the
    // pin, expressed in the tibia frame. du/dq = R(-q) (t' + (t_y, -t_x)).
    double dtx = 0.0;
    double dty = 0.0;
    const double tx = k_t * evaluateSpline(*curve.tx, q, &dtx);
    const double ty = k_t * (evaluateSpline(*curve.ty, q, &dty) - curve.knee_y);
    const double gx = k_t * dtx + ty;
    const double gy = k_t * dty - tx;
    p.a += cq * tx + sq * ty;
    p.b += -sq * tx + cq * ty;
    p.da += cq * gx + sq * gy;
    p.db += -sq * gx + cq * gy;
  }
  return p;
}

// Joint state shared by all points of one evaluation (everything in the pelvis frame: the
// pelvis pose does not change lengths).
struct Frames {
  double hx, hy, hz;  // hip centre
  double ch, sh;      // femur orientation, cos/sin(q_h)
  double cs, ss;      // tibia orientation, cos/sin(q_h + q_k)
  double kx, ky;      // knee centre
  double calcn_x, calcn_y, calcn_z;
  double k_t, k_s;
  double q_knee, ck, sk;  // knee angle and its cos/sin
};

// A point in the pelvis frame and its in-plane derivatives (rotations are about z).
struct PointState {
  double x, y, z;
  double dh_x, dh_y;  // d/dq_hip
  double dk_x, dk_y;  // d/dq_knee
};

PointState pointState(Segment segment, double lx, double ly, double lz, const KneeCurve* curve,
                      const Frames& f) {
  PointState p{};
  switch (segment) {
    case Segment::pelvis:
      p.x = lx;
      p.y = ly;
      p.z = lz;
      break;
    case Segment::femur: {
      const double vx = f.ch * lx - f.sh * ly;
      const double vy = f.sh * lx + f.ch * ly;
      p.x = f.hx + vx;
      p.y = f.hy + vy;
      p.z = f.hz + lz;
      p.dh_x = -vy;
      p.dh_y = vx;
      break;
    }
    case Segment::tibia:
    case Segment::calcn: {
      double a = lx;
      double b = ly;
      double da = 0.0;
      double db = 0.0;
      p.z = f.hz + lz;
      if (curve != nullptr) {
        const CurvePoint c = evaluateCurve(*curve, f.q_knee, f.ck, f.sk, f.k_t, f.k_s);
        a = c.a;
        b = c.b;
        da = c.da;
        db = c.db;
      }
      if (segment == Segment::calcn) {
        a += f.calcn_x;
        b += f.calcn_y;
        p.z += f.calcn_z;
      }
      const double wx = f.cs * a - f.ss * b;
      const double wy = f.ss * a + f.cs * b;
      p.x = f.kx + wx;
      p.y = f.ky + wy;
      // Hip rotation turns the point about H, knee rotation about K; a moving point adds
      // its own velocity along the curve.
      p.dh_x = -(p.y - f.hy);
      p.dh_y = p.x - f.hx;
      p.dk_x = -wy + (f.cs * da - f.ss * db);
      p.dk_y = wx + (f.ss * da + f.cs * db);
      break;
    }
  }
  return p;
}

struct SegmentLength {
  double length, d_hip, d_knee;
};

SegmentLength straight(const PointState& a, const PointState& b) {
  const double ex = b.x - a.x;
  const double ey = b.y - a.y;
  const double ez = b.z - a.z;
  const double len = std::sqrt(ex * ex + ey * ey + ez * ez);
  if (len <= 0.0) return {0.0, 0.0, 0.0};
  const double inv = 1.0 / len;
  return {len, (ex * (b.dh_x - a.dh_x) + ey * (b.dh_y - a.dh_y)) * inv,
          (ex * (b.dk_x - a.dk_x) + ey * (b.dk_y - a.dk_y)) * inv};
}

// Shortest path from a to b over a cylinder (axis z, centre c) travelled in direction
// s = +1 (counterclockwise) or -1. In the plane it is tangent, arc, tangent; on the
// unrolled cylinder the path is straight, so the 3-D length is hypot(planar, dz). The
// planar gradient with respect to an end point is the unit vector from its tangent point
// to it (the string's tension direction), and moving the centre counts with the opposite
// sign: dL = e_a . (da - dc) + e_b . (db - dc).
SegmentLength wrapped(const PointState& a, const PointState& b, const PointState& c, double radius,
                      double s) {
  const double ax = a.x - c.x;
  const double ay = a.y - c.y;
  const double bx = b.x - c.x;
  const double by = b.y - c.y;
  const double da2 = ax * ax + ay * ay;
  const double db2 = bx * bx + by * by;
  const double r2 = radius * radius;
  // An end point inside the cylinder has no tangent: keep the straight line.
  if (da2 <= r2 || db2 <= r2) return straight(a, b);
  const double ta = std::sqrt(da2 - r2);
  const double tb = std::sqrt(db2 - r2);
  // Unit directions from the centre to the tangent points.
  const double nax = (radius * ax - s * ta * ay) / da2;
  const double nay = (radius * ay + s * ta * ax) / da2;
  const double nbx = (radius * bx + s * tb * by) / db2;
  const double nby = (radius * by - s * tb * bx) / db2;
  const double phi = s * std::atan2(nax * nby - nay * nbx, nax * nbx + nay * nby);
  if (phi <= 0.0) return straight(a, b);  // the straight line clears the cylinder
  const double planar = ta + radius * phi + tb;
  const double dz = b.z - a.z;
  const double len = std::sqrt(planar * planar + dz * dz);
  // e_a = (a - T_a) / ta, e_b = (b - T_b) / tb, with T = c + radius * n.
  const double eax = (ax - radius * nax) / ta;
  const double eay = (ay - radius * nay) / ta;
  const double ebx = (bx - radius * nbx) / tb;
  const double eby = (by - radius * nby) / tb;
  const double d_hip = eax * (a.dh_x - c.dh_x) + eay * (a.dh_y - c.dh_y) + ebx * (b.dh_x - c.dh_x) +
                       eby * (b.dh_y - c.dh_y);
  const double d_knee = eax * (a.dk_x - c.dk_x) + eay * (a.dk_y - c.dk_y) +
                        ebx * (b.dk_x - c.dk_x) + eby * (b.dk_y - c.dk_y);
  const double k = planar / len;
  return {len, k * d_hip, k * d_knee};
}

}  // namespace

MuscleGeometry evaluatePath(const MusclePath& path, double q_hip_rad, double q_knee_rad,
                            const LegScale& scale) {
  const double z_sign = path.side == Side::right ? 1.0 : -1.0;
  Frames f{};
  f.k_t = scale.thigh_m / g::kThigh_m;
  f.k_s = scale.shank_m / g::kShank_m;
  f.q_knee = q_knee_rad;
  f.ck = std::cos(q_knee_rad);
  f.sk = std::sin(q_knee_rad);
  f.hx = g::kHipInPelvis_m[0];
  f.hy = g::kHipInPelvis_m[1];
  f.hz = z_sign * g::kHipInPelvis_m[2];
  f.ch = std::cos(q_hip_rad);
  f.sh = std::sin(q_hip_rad);
  f.cs = f.ch * f.ck - f.sh * f.sk;  // cos/sin(q_h + q_k)
  f.ss = f.sh * f.ck + f.ch * f.sk;
  // Knee = H + R(q_h) (0, -L_t).
  f.kx = f.hx + scale.thigh_m * f.sh;
  f.ky = f.hy - scale.thigh_m * f.ch;
  f.calcn_x = f.k_s * g::kCalcnInTibia_m[0];
  f.calcn_y = f.k_s * g::kCalcnInTibia_m[1];
  f.calcn_z = z_sign * g::kCalcnInTibia_m[2];

  const WrapCylinder& w = path.wrap;
  const bool has_wrap = w.radius_m > 0.0;
  const PointState centre =
      has_wrap ? pointState(w.segment, w.x, w.y, 0.0, nullptr, f) : PointState{};
  const double direction = w.clockwise ? -1.0 : 1.0;

  double length = 0.0;
  double dl_dqh = 0.0;
  double dl_dqk = 0.0;
  PointState prev{};
  const int count = static_cast<int>(path.points.size());
  for (int i = 0; i < count; ++i) {
    const PathPoint& p = path.points[static_cast<std::size_t>(i)];
    const PointState cur = pointState(p.segment, p.x, p.y, p.z, p.curve, f);
    if (i > 0) {
      const SegmentLength seg = has_wrap && w.after_point == i - 1
                                    ? wrapped(prev, cur, centre, w.radius_m, direction)
                                    : straight(prev, cur);
      length += seg.length;
      dl_dqh += seg.d_hip;
      dl_dqk += seg.d_knee;
    }
    prev = cur;
  }
  MuscleGeometry out;
  out.length_m = length;
  out.moment_arm_hip_m = -dl_dqh;
  out.moment_arm_knee_m = -dl_dqk;
  if (path.moment_arm_scale != 1.0) {  // the identity skips it: the model's path to the bit
    const double s = path.moment_arm_scale;
    out.length_m = path.reference_length_m + s * (length - path.reference_length_m);
    out.moment_arm_hip_m *= s;
    out.moment_arm_knee_m *= s;
  }
  return out;
}

namespace {

MusclePath pathWithFileParameters(const g::MuscleSpec& spec, Side side, const LegScale& scale) {
  const double k_t = scale.thigh_m / g::kThigh_m;
  const double k_s = scale.shank_m / g::kShank_m;
  const double z_sign = side == Side::right ? 1.0 : -1.0;
  MusclePath path;
  path.name = std::string(spec.name) + (side == Side::right ? "_r" : "_l");
  path.id = spec.id;
  path.side = side;
  path.parameters = spec.parameters;
  path.points.reserve(static_cast<std::size_t>(spec.point_count));
  for (int i = 0; i < spec.point_count; ++i) {
    const g::PointSpec& s = spec.points[static_cast<std::size_t>(i)];
    // Pelvis unscaled, femur by k_t, tibia and calcaneus by k_s; z (width) never scaled.
    const double k = s.segment == Segment::pelvis ? 1.0 : s.segment == Segment::femur ? k_t : k_s;
    PathPoint p;
    p.segment = s.segment;
    p.x = k * s.x;
    p.y = k * s.y;
    p.z = z_sign * s.z;
    p.curve = s.curve;
    if (p.curve != nullptr) {
      const CurvePoint c = evaluateCurve(*p.curve, 0.0, 1.0, 0.0, k_t, k_s);
      p.x = c.a;
      p.y = c.b;
    }
    path.points.push_back(p);
  }
  const g::WrapSpec& w = spec.wrap;
  if (w.radius > 0.0) {
    const double k = w.segment == Segment::pelvis ? 1.0 : w.segment == Segment::femur ? k_t : k_s;
    path.wrap = {w.segment, k * w.x, k * w.y, k * w.radius, w.after_point, w.clockwise};
  }
  return path;
}

}  // namespace

std::vector<MusclePath> buildLegMuscles(Side side, const LegScale& scale) {
  const LegScale nominal;
  std::vector<MusclePath> muscles;
  muscles.reserve(kMusclesPerLeg);
  for (const g::MuscleSpec& spec : g::rightLegSpecs()) {
    MusclePath path = pathWithFileParameters(spec, side, scale);
    // OpenSim's scaling rule: fibre and tendon lengths follow the muscle-tendon length at
    // the reference posture (hip 0, knee 0), so normalised fibre lengths are preserved.
    const double l_nominal =
        evaluatePath(pathWithFileParameters(spec, side, nominal), 0.0, 0.0, nominal).length_m;
    const double l_scaled = evaluatePath(path, 0.0, 0.0, scale).length_m;
    const double ratio = l_scaled / l_nominal;
    path.parameters.optimal_fiber_length_m *= ratio;
    path.parameters.tendon_slack_length_m *= ratio;
    muscles.push_back(std::move(path));
  }
  return muscles;
}

}  // namespace fes::model

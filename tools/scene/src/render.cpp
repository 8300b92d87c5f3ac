// CPU ray caster for SceneWorld frames. See render.hpp for the model and README.md for the
// ground-truth rules. Hot loops are allocation-free and silent.
#include "gapf/scene/render.hpp"

#include "noise.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace gapf::scene {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr float kInf = std::numeric_limits<float>::infinity();

enum Material : std::uint8_t {
  kCanopy, kTrunk, kPole, kSignFront, kSignBack, kMetal, kWall, kGableRoof, kFlatRoof, kCarBody,
  kCarGlass, kFixture, kTwig, kBusBody, kPerson, kLampHead
};

struct Plane {
  Vec3 n;  // outward unit normal; inside is n.p <= d
  double d;
  std::uint8_t mat;
};

struct Part {
  // Porous: a sphere filled with a procedural medium (foliage with gaps, or twigs), hit where the
  // density along the ray first exceeds a threshold. Capsule: segment c..c2 with radius r.
  enum Kind : std::uint8_t { Sphere, Cylinder, Convex, Porous, Capsule } kind = Sphere;
  Vec3 c = Vec3::Zero();  // sphere centre; cylinder axis point (x, y); capsule end
  Vec3 c2 = Vec3::Zero(); // capsule other end
  double r = 0.0;         // sphere / cylinder radius
  double z0 = 0.0, z1 = 0.0;  // cylinder extent
  int first_plane = 0, n_planes = 0;
  std::uint8_t mat = kCanopy;
  std::uint8_t medium = 0;  // Porous: 1 foliage, 2 twigs
  std::uint32_t seed = 0;   // Porous: noise seed
  float freq = 1.0f, thr = 0.5f;  // Porous: noise frequency [1/m], threshold (foliage) or half width (twigs)
};

// One renderable object: its parts, class and appearance.
struct Obj {
  int cls = -1;  // ObstacleClass as int, -1 for distractors
  const std::string* id = nullptr;
  int first_part = 0, n_parts = 0;
  Vec3 lo, hi;  // world bounds
  cv::Vec3f col[4];  // appearance colours (BGR, 0..1), meaning per class
  bool real = false;  // real-photo look (RenderConfig::realistic)
  int roof_kind = 0, wall_kind = 0;
  bool balconies = false, shop_front = false, skylights = false;
  cv::Vec3f col2[4];  // more colours for the real look
  double q0 = 0, q1 = 0;  // real look: seam/tile spacing, skylight spacing [m]
  std::uint32_t tex = 0;
  int variant = 0;
  // Texture frame: origin and two in-plane axes (sign plate, building).
  Vec3 origin = Vec3::Zero(), ax = Vec3::UnitX(), ay = Vec3::UnitY();
  double p0 = 0, p1 = 0, p2 = 0;
};

struct Scene {
  std::vector<Obj> objs;
  std::vector<Part> parts;
  std::vector<Plane> planes;
};

cv::Vec3f rgb(double r, double g, double b) {
  return cv::Vec3f(static_cast<float>(b), static_cast<float>(g), static_cast<float>(r));
}

class LookRng {
 public:
  explicit LookRng(std::uint64_t look) : rng_(look) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  cv::Vec3f jitter(cv::Vec3f c, double amount) {
    const double k = uni(1.0 - amount, 1.0 + amount);
    return cv::Vec3f(static_cast<float>(std::clamp(c[0] * k * uni(0.95, 1.05), 0.0, 1.0)),
                     static_cast<float>(std::clamp(c[1] * k * uni(0.95, 1.05), 0.0, 1.0)),
                     static_cast<float>(std::clamp(c[2] * k * uni(0.95, 1.05), 0.0, 1.0)));
  }
  std::uint32_t u32() { return static_cast<std::uint32_t>(rng_()); }

 private:
  std::mt19937_64 rng_;
};

// ---- scene building ---------------------------------------------------------------------------

void addBox(Scene& s, const Vec3& centre, const Vec3& ax, const Vec3& ay, const Vec3& az,
            const Vec3& half, const std::uint8_t mats[6]) {
  // Faces: +ax, -ax, +ay, -ay, +az, -az.
  const Vec3 axes[3] = {ax, ay, az};
  for (int k = 0; k < 3; ++k) {
    for (int sgn = 0; sgn < 2; ++sgn) {
      const Vec3 n = sgn == 0 ? axes[k] : Vec3(-axes[k]);
      s.planes.push_back({n, n.dot(centre) + half[k], mats[2 * k + sgn]});
    }
  }
}

void beginObj(Scene& s, Obj& o) { o.first_part = static_cast<int>(s.parts.size()); }
void endObj(Scene& s, Obj& o) {
  o.n_parts = static_cast<int>(s.parts.size()) - o.first_part;
  s.objs.push_back(o);
}
Part convexFromLastPlanes(Scene& s, int n) {
  Part p;
  p.kind = Part::Convex;
  p.first_plane = static_cast<int>(s.planes.size()) - n;
  p.n_planes = n;
  return p;
}

// An obstacle's Obj: class, id and texture seed (the look's first draw).
Obj obstacleObj(ObstacleClass cls, const std::string& id, LookRng& lr) {
  Obj o;
  o.cls = static_cast<int>(cls);
  o.id = &id;
  o.tex = lr.u32();
  return o;
}
Part sphere(const Vec3& c, double r, std::uint8_t mat) {
  Part p;
  p.kind = Part::Sphere;
  p.c = c;
  p.r = r;
  p.mat = mat;
  return p;
}
// A vertical cylinder standing on `base`, up to z1.
Part cylinder(const Vec3& base, double r, double z1, std::uint8_t mat) {
  Part p;
  p.kind = Part::Cylinder;
  p.c = base;
  p.r = r;
  p.z0 = base.z();
  p.z1 = z1;
  p.mat = mat;
  return p;
}
// World bounds of something standing on `base` within radius r of its axis, up to z_top.
void standingBounds(Obj& o, const Vec3& base, double r, double z_top) {
  o.lo = Vec3(base.x() - r, base.y() - r, base.z());
  o.hi = Vec3(base.x() + r, base.y() + r, z_top);
}

// The i-th of n lobes in the ring around a crown (c, R), touching its bounding sphere
// horizontally; draws its radius, angle and height from lr in that order.
struct RingLobe {
  Vec3 centre;
  double radius;
};
RingLobe ringLobe(LookRng& lr, const Vec3& c, double R, double phase, int i, int n) {
  const double rl = R * lr.uni(0.42, 0.58);
  const double a = phase + 2 * M_PI * (i + lr.uni(-0.25, 0.25)) / n;
  const double dz = lr.uni(-0.25, 0.2) * (R - rl);
  const double rad = std::sqrt(std::max(0.0, (R - rl) * (R - rl) - dz * dz));
  return {c + Vec3(rad * std::cos(a), rad * std::sin(a), dz), rl};
}

// A tree's object bounds: its canopy sphere, down to the trunk's foot.
void endCrown(Scene& s, Obj& o, const Tree& t) {
  const Vec3 c = t.canopyCentre();
  const double R = t.canopy_radius;
  o.lo = Vec3(c.x() - R, c.y() - R, t.base_W.z());
  o.hi = c.array() + R;
  endObj(s, o);
}

void addTree(Scene& s, const Tree& t) {
  LookRng lr(t.look);
  Obj o = obstacleObj(ObstacleClass::Tree, t.id, lr);
  const cv::Vec3f greens[] = {rgb(0.20, 0.36, 0.12), rgb(0.26, 0.40, 0.15), rgb(0.16, 0.30, 0.14),
                              rgb(0.30, 0.42, 0.18), rgb(0.22, 0.33, 0.10), rgb(0.34, 0.38, 0.16)};
  o.col[0] = lr.jitter(greens[lr.pick(6)], 0.15);
  o.col[1] = lr.jitter(rgb(0.33, 0.25, 0.17), 0.15);  // trunk
  o.p0 = lr.uni(1.2, 2.6);                            // foliage clump frequency [1/m]
  beginObj(s, o);
  const Vec3 c = t.canopyCentre();
  const double R = t.canopy_radius;
  s.parts.push_back(cylinder(t.base_W, t.trunk_radius, c.z(), kTrunk));
  // Canopy lobes, all inside the bounding sphere (c, R): a central lobe and a ring of lobes that
  // touch the bounding sphere horizontally, so the canopy outline from above is about R.
  s.parts.push_back(sphere(c + Vec3(0, 0, 0.1 * R), 0.72 * R, kCanopy));
  const int n = 5 + lr.pick(3);
  const double phase = lr.uni(0, 2 * M_PI);
  for (int i = 0; i < n; ++i) {
    const RingLobe l = ringLobe(lr, c, R, phase, i, n);
    s.parts.push_back(sphere(l.centre, l.radius, kCanopy));
  }
  endCrown(s, o, t);
}

void addPole(Scene& s, const Pole& p) {
  LookRng lr(p.look);
  Obj o = obstacleObj(ObstacleClass::Pole, p.id, lr);
  const cv::Vec3f kinds[] = {rgb(0.62, 0.61, 0.58), rgb(0.36, 0.27, 0.18), rgb(0.30, 0.32, 0.33),
                             rgb(0.55, 0.56, 0.55)};
  o.variant = lr.pick(4);
  o.col[0] = lr.jitter(kinds[o.variant], 0.1);
  beginObj(s, o);
  s.parts.push_back(cylinder(p.base_W, p.radius, p.base_W.z() + p.height, kPole));
  standingBounds(o, p.base_W, p.radius, p.base_W.z() + p.height);
  endObj(s, o);
}

void addSign(Scene& s, const Sign& g) {
  LookRng lr(g.look);
  Obj o = obstacleObj(ObstacleClass::Sign, g.id, lr);
  // Plate face / border colours: blue-white, red-white, yellow-black, green-white, white-red.
  const cv::Vec3f faces[] = {rgb(0.08, 0.25, 0.62), rgb(0.75, 0.10, 0.10), rgb(0.92, 0.78, 0.10),
                             rgb(0.06, 0.45, 0.22), rgb(0.92, 0.92, 0.90)};
  const cv::Vec3f borders[] = {rgb(0.95, 0.95, 0.95), rgb(0.95, 0.95, 0.95), rgb(0.08, 0.08, 0.08),
                               rgb(0.95, 0.95, 0.95), rgb(0.78, 0.08, 0.08)};
  o.variant = lr.pick(5);
  o.col[0] = lr.jitter(faces[o.variant], 0.08);
  o.col[1] = lr.jitter(borders[o.variant], 0.05);
  o.col[2] = lr.jitter(rgb(0.62, 0.63, 0.64), 0.1);  // galvanised back and post
  beginObj(s, o);
  const double h = g.heading_deg * kDegToRad;
  const Vec3 nrm(std::sin(h), std::cos(h), 0.0);   // plate faces this way
  const Vec3 across(std::cos(h), -std::sin(h), 0.0);
  const double t = Sign::kPlateThickness;
  const Vec3 centre = g.base_W + Vec3(0, 0, g.height - 0.5 * g.plate_h) + nrm * (g.pole_radius + 0.5 * t);
  s.parts.push_back(cylinder(g.base_W, g.pole_radius, g.base_W.z() + g.height - 0.1 * g.plate_h, kMetal));
  const std::uint8_t mats[6] = {kMetal, kMetal, kSignFront, kSignBack, kMetal, kMetal};
  addBox(s, centre, across, nrm, Vec3::UnitZ(), Vec3(0.5 * g.plate_w, 0.5 * t, 0.5 * g.plate_h), mats);
  s.parts.push_back(convexFromLastPlanes(s, 6));
  o.origin = centre;
  o.ax = across;
  o.ay = Vec3::UnitZ();
  o.p0 = 0.5 * g.plate_w;
  o.p1 = 0.5 * g.plate_h;
  const double r = std::hypot(0.5 * g.plate_w, g.pole_radius + t);
  standingBounds(o, g.base_W, r, g.base_W.z() + g.height);
  endObj(s, o);
}

// Real-photo palettes and surface kinds for a building (drawn after the classic look's draws, so
// the classic look is unchanged).
void realBuildingLook(Obj& o, const Building& b, LookRng& lr) {
  o.real = true;
  const cv::Vec3f plaster[] = {rgb(0.88, 0.86, 0.80), rgb(0.92, 0.90, 0.86), rgb(0.86, 0.78, 0.55),
                               rgb(0.80, 0.70, 0.60), rgb(0.72, 0.78, 0.80), rgb(0.84, 0.72, 0.70),
                               rgb(0.70, 0.70, 0.68), rgb(0.95, 0.95, 0.93)};
  o.wall_kind = lr.pick(10);  // 0-5 plaster, 6-7 brick, 8 concrete panels, 9 glass curtain wall
  if (o.wall_kind <= 5) o.col[0] = lr.jitter(plaster[lr.pick(8)], 0.08);
  else if (o.wall_kind <= 7) o.col[0] = lr.jitter(lr.pick(2) ? rgb(0.58, 0.30, 0.22) : rgb(0.70, 0.52, 0.38), 0.1);
  else if (o.wall_kind == 8) o.col[0] = lr.jitter(rgb(0.68, 0.67, 0.64), 0.1);
  else o.col[0] = lr.jitter(lr.pick(2) ? rgb(0.22, 0.32, 0.38) : rgb(0.30, 0.38, 0.36), 0.15);
  o.col[2] = lr.jitter(lr.pick(3) ? rgb(0.14, 0.18, 0.22) : rgb(0.35, 0.42, 0.48), 0.2);  // glass
  o.col2[0] = lr.jitter(rgb(0.92, 0.92, 0.90), 0.05);  // window frames, balcony slabs
  const cv::Vec3f signs[] = {rgb(0.75, 0.10, 0.10), rgb(0.10, 0.25, 0.60), rgb(0.95, 0.80, 0.10),
                             rgb(0.10, 0.45, 0.20), rgb(0.95, 0.95, 0.95)};
  o.col2[1] = signs[lr.pick(5)];  // shop signage band
  const double footprint = b.size_x * b.size_y;
  o.balconies = b.height > 8.0 && lr.uni(0, 1) < 0.45;
  o.shop_front = b.height > 6.0 && lr.uni(0, 1) < 0.4;
  o.variant = footprint > 1500.0 || b.height < 3.7 ? 2 : (lr.uni(0, 1) < 0.15 ? 2 : lr.pick(2));
  if (b.roof == RoofStyle::Gable) {
    o.roof_kind = lr.pick(3);  // 0 tiles, 1 metal sheet, 2 shingles
    const cv::Vec3f tiles[] = {rgb(0.62, 0.28, 0.18), rgb(0.52, 0.24, 0.17), rgb(0.70, 0.40, 0.24),
                               rgb(0.40, 0.30, 0.26)};
    const cv::Vec3f metal[] = {rgb(0.20, 0.38, 0.28), rgb(0.58, 0.58, 0.58), rgb(0.50, 0.16, 0.14),
                               rgb(0.22, 0.30, 0.45), rgb(0.70, 0.71, 0.72)};
    const cv::Vec3f shingle[] = {rgb(0.25, 0.25, 0.27), rgb(0.35, 0.28, 0.24), rgb(0.45, 0.45, 0.44)};
    o.col[1] = o.roof_kind == 0 ? lr.jitter(tiles[lr.pick(4)], 0.1)
             : o.roof_kind == 1 ? lr.jitter(metal[lr.pick(5)], 0.08)
                                : lr.jitter(shingle[lr.pick(3)], 0.1);
  } else {
    o.roof_kind = footprint > 1200.0 && lr.uni(0, 1) < 0.5 ? 2 : lr.pick(4);  // 0 membrane, 1 gravel, 2 metal, 3 patched tar
    const cv::Vec3f flats[] = {rgb(0.55, 0.55, 0.54), rgb(0.40, 0.40, 0.40), rgb(0.68, 0.67, 0.64),
                               rgb(0.30, 0.30, 0.31), rgb(0.78, 0.78, 0.77), rgb(0.50, 0.47, 0.42),
                               rgb(0.45, 0.50, 0.48), rgb(0.60, 0.35, 0.30)};
    o.col[1] = lr.jitter(flats[lr.pick(8)], 0.1);
    o.skylights = footprint > 300.0 && lr.uni(0, 1) < 0.35;
  }
  o.col[3] = lr.jitter(lr.pick(3) ? rgb(0.72, 0.72, 0.70) : rgb(0.45, 0.42, 0.40), 0.12);  // roof units
  o.col2[2] = lr.jitter(rgb(0.75, 0.82, 0.88), 0.1);  // skylight glass
  o.q0 = lr.uni(0.5, 1.2);  // metal seam / tile spacing [m]
  o.q1 = lr.uni(4.0, 9.0);  // skylight spacing [m]
}

void addBuilding(Scene& s, const Building& b, bool real) {
  LookRng lr(b.look);
  Obj o = obstacleObj(ObstacleClass::Building, b.id, lr);
  const cv::Vec3f walls[] = {rgb(0.85, 0.82, 0.74), rgb(0.78, 0.74, 0.66), rgb(0.62, 0.60, 0.58),
                             rgb(0.66, 0.38, 0.28), rgb(0.88, 0.86, 0.82), rgb(0.74, 0.66, 0.50)};
  const cv::Vec3f gables[] = {rgb(0.62, 0.26, 0.16), rgb(0.50, 0.22, 0.15), rgb(0.30, 0.30, 0.32),
                              rgb(0.20, 0.20, 0.22), rgb(0.45, 0.35, 0.28)};
  const cv::Vec3f flats[] = {rgb(0.52, 0.52, 0.50), rgb(0.38, 0.38, 0.37), rgb(0.62, 0.60, 0.56),
                             rgb(0.28, 0.28, 0.29), rgb(0.70, 0.70, 0.70)};
  o.col[0] = lr.jitter(walls[lr.pick(6)], 0.08);
  o.col[1] = b.roof == RoofStyle::Gable ? lr.jitter(gables[lr.pick(5)], 0.1) : lr.jitter(flats[lr.pick(5)], 0.1);
  o.col[2] = lr.jitter(rgb(0.16, 0.20, 0.24), 0.2);  // windows
  o.p0 = lr.uni(2.4, 3.6);                           // window spacing
  o.p1 = lr.uni(2.8, 3.3);                           // floor height
  o.variant = lr.pick(3);                            // window style (2 = no windows, e.g. a barn)
  o.col[3] = lr.pick(2) ? lr.jitter(rgb(0.70, 0.70, 0.68), 0.1) : lr.jitter(rgb(0.45, 0.30, 0.25), 0.1);
  if (real) realBuildingLook(o, b, lr);
  beginObj(s, o);
  const double hx = 0.5 * b.size_x, hy = 0.5 * b.size_y;
  const Vec3 c = b.centre_W;
  const double z0 = c.z(), zt = c.z() + b.height;
  if (b.roof == RoofStyle::Flat) {
    // Roof units (air conditioning, stair houses) reach the building's height; the roof itself
    // lies that much lower, so everything stays inside the planning Box.
    int n_units = std::min(hx, hy) > 3.0 ? lr.pick(4) : 0;
    double unit_h = n_units > 0 ? std::min(lr.uni(0.6, 1.6), 0.3 * b.height) : 0.0;
    if (real && std::min(hx, hy) > 3.0) {
      // Real roofs carry many units: vents, air conditioners, lift and stair houses.
      n_units = lr.pick(std::clamp(static_cast<int>(hx * hy / 40.0), 2, 24));
      unit_h = n_units > 0 ? std::min(lr.uni(0.8, 3.0), 0.3 * b.height) : 0.0;
    }
    const double roof_z = b.height - unit_h;
    const std::uint8_t mats[6] = {kWall, kWall, kWall, kWall, kFlatRoof, kWall};
    addBox(s, c + Vec3(0, 0, 0.5 * roof_z), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(),
           Vec3(hx, hy, 0.5 * roof_z), mats);
    s.parts.push_back(convexFromLastPlanes(s, 6));
    for (int k = 0; k < n_units; ++k) {
      const double big = real && lr.uni(0, 1) < 0.2 ? 2.0 : 1.0;
      const double ux = lr.uni(0.6, std::min(3.0 * big, 0.4 * hx)), uy = lr.uni(0.6, std::min(3.0 * big, 0.4 * hy));
      const double h_unit = real ? unit_h * lr.uni(0.35, 1.0) : unit_h;
      const Vec3 uc = c + Vec3(lr.uni(-1, 1) * (hx - ux - 0.5), lr.uni(-1, 1) * (hy - uy - 0.5), roof_z + 0.5 * h_unit);
      const std::uint8_t um[6] = {kFixture, kFixture, kFixture, kFixture, kFixture, kFixture};
      addBox(s, uc, Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(ux * 0.5, uy * 0.5, 0.5 * h_unit), um);
      s.parts.push_back(convexFromLastPlanes(s, 6));
    }
  } else {
    // Convex pentagonal prism: walls to the eaves, two roof planes meeting at the ridge, which
    // runs along the longer side.
    const bool ridge_x = b.size_x >= b.size_y;
    const double eave = zt - b.roof_height;
    const double half_across = ridge_x ? hy : hx;
    const Vec3 across = ridge_x ? Vec3::UnitY() : Vec3::UnitX();
    const Vec3 along = ridge_x ? Vec3::UnitX() : Vec3::UnitY();
    const double half_along = ridge_x ? hx : hy;
    s.planes.push_back({along, along.dot(c) + half_along, kWall});
    s.planes.push_back({-along, -along.dot(c) + half_along, kWall});
    s.planes.push_back({across, across.dot(c) + half_across, kWall});
    s.planes.push_back({-across, -across.dot(c) + half_across, kWall});
    s.planes.push_back({-Vec3::UnitZ(), -z0, kWall});
    if (real && b.size_x * b.size_y > 800.0 && lr.uni(0, 1) < 0.6) {
      // Barrel roof of a hall or arena: facets of a circular arc from eave to eave (still convex,
      // still inside the planning Box).
      const int k = 8;
      const double hr = b.roof_height, rad = (half_across * half_across + hr * hr) / (2.0 * hr);
      const double a0 = std::asin(std::min(1.0, half_across / rad));
      auto arc = [&](int i) {
        const double a = -a0 + 2.0 * a0 * i / k;
        return Vec3(rad * std::sin(a), 0.0, rad * std::cos(a) - (rad - hr));
      };
      for (int i = 0; i < k; ++i) {
        const Vec3 p0 = arc(i), p1 = arc(i + 1);
        const Vec3 t = (p1 - p0).normalized();
        const Vec3 n2(-t.z(), 0.0, t.x());  // outward (up) normal in (across, z)
        const Vec3 n = (n2.x() * across + n2.z() * Vec3::UnitZ()).normalized();
        const Vec3 pt = c + p0.x() * across + Vec3(0, 0, eave - z0 + p0.z());
        s.planes.push_back({n, n.dot(pt), kGableRoof});
      }
      s.parts.push_back(convexFromLastPlanes(s, 5 + k));
    } else {
      for (int sgn : {1, -1}) {
        const Vec3 n = (sgn * b.roof_height * across + half_across * Vec3::UnitZ()).normalized();
        const Vec3 eave_pt = c + sgn * half_across * across + Vec3(0, 0, eave - z0);
        s.planes.push_back({n, n.dot(eave_pt), kGableRoof});
      }
      s.parts.push_back(convexFromLastPlanes(s, 7));
    }
    o.ax = along;  // tile rows run along the ridge
    if (lr.uni(0, 1) < 0.6) {
      // A chimney on one slope near the ridge, its top below the ridge (inside the bounds).
      const double cw = lr.uni(0.5, 0.9);
      const double pos_along = lr.uni(-0.7, 0.7) * (half_along - cw);
      const double pos_across = (lr.uni(0, 1) < 0.5 ? 1 : -1) * lr.uni(0.15, 0.4) * half_across;
      const double top = zt - 0.05;
      const double bottom = eave;
      const std::uint8_t mats[6] = {kFixture, kFixture, kFixture, kFixture, kFixture, kFixture};
      addBox(s, c + along * pos_along + across * pos_across + Vec3(0, 0, 0.5 * (top + bottom) - z0), along, across,
             Vec3::UnitZ(), Vec3(0.5 * cw, 0.5 * cw, 0.5 * (top - bottom)), mats);
      s.parts.push_back(convexFromLastPlanes(s, 6));
    }
  }
  o.origin = c;
  o.p2 = std::min(hx, hy);
  o.lo = Vec3(c.x() - hx, c.y() - hy, z0);
  o.hi = Vec3(c.x() + hx, c.y() + hy, zt);
  endObj(s, o);
}

// A car's painted body and its glass cabin (half as long as cab * length), boxes along fwd.
void addCarBoxes(Scene& s, const Car& car, const Vec3& fwd, const Vec3& side, double cab) {
  const double body_top = 0.58 * car.height, body_bottom = 0.18 * car.height;
  const std::uint8_t body[6] = {kCarBody, kCarBody, kCarBody, kCarBody, kCarBody, kCarBody};
  addBox(s, car.centre_W + Vec3(0, 0, 0.5 * (body_top + body_bottom)), fwd, side, Vec3::UnitZ(),
         Vec3(0.5 * car.length, 0.5 * car.width, 0.5 * (body_top - body_bottom)), body);
  s.parts.push_back(convexFromLastPlanes(s, 6));
  const std::uint8_t cabin[6] = {kCarGlass, kCarGlass, kCarGlass, kCarGlass, kCarBody, kCarBody};
  addBox(s, car.centre_W + Vec3(0, 0, 0.5 * (body_top + car.height)) - fwd * 0.06 * car.length, fwd,
         side, Vec3::UnitZ(), Vec3(cab * car.length, 0.44 * car.width, 0.5 * (car.height - body_top)), cabin);
  s.parts.push_back(convexFromLastPlanes(s, 6));
}

// Cars, buses and people are distractors: no obstacle class (Obj::cls stays -1).
void addCar(Scene& s, const Car& car) {
  LookRng lr(car.look);
  Obj o;
  o.id = &car.id;
  const cv::Vec3f paints[] = {rgb(0.90, 0.90, 0.90), rgb(0.08, 0.08, 0.09), rgb(0.62, 0.63, 0.65),
                              rgb(0.65, 0.08, 0.07), rgb(0.10, 0.20, 0.50), rgb(0.35, 0.36, 0.38),
                              rgb(0.85, 0.85, 0.82)};
  o.col[0] = lr.jitter(paints[lr.pick(7)], 0.05);
  o.col[1] = rgb(0.06, 0.07, 0.09);
  beginObj(s, o);
  const double h = car.heading_deg * kDegToRad;
  const Vec3 fwd(std::sin(h), std::cos(h), 0.0), side(std::cos(h), -std::sin(h), 0.0);
  addCarBoxes(s, car, fwd, side, 0.27);
  standingBounds(o, car.centre_W, 0.5 * std::hypot(car.length, car.width), car.centre_W.z() + car.height);
  endObj(s, o);
}

// ---- real-photo look ---------------------------------------------------------------------------

Part porous(const Vec3& c, double r, std::uint8_t medium, std::uint32_t seed, double freq, double thr, std::uint8_t mat) {
  Part p = sphere(c, r, mat);
  p.kind = Part::Porous;
  p.medium = medium;
  p.seed = seed;
  p.freq = static_cast<float>(freq);
  p.thr = static_cast<float>(thr);
  return p;
}
Part capsule(const Vec3& a, const Vec3& b, double r, std::uint8_t mat) {
  Part p;
  p.kind = Part::Capsule;
  p.c = a;
  p.c2 = b;
  p.r = r;
  p.mat = mat;
  return p;
}

// Leafy crowns (porous lobes: gaps, ragged outline, self-shadow), leafless trees (branch capsules
// and a twig medium you can see the ground through) and conifers (stacked narrowing lobes), all
// inside the tree's bounding sphere, so toObstacles stays exact.
void addTreeReal(Scene& s, const Tree& t) {
  LookRng lr(t.look);
  Obj o = obstacleObj(ObstacleClass::Tree, t.id, lr);
  o.real = true;
  const Vec3 c = t.canopyCentre();
  const double R = t.canopy_radius;
  const double kind = lr.uni(0, 1);
  o.col[1] = lr.jitter(rgb(0.30, 0.26, 0.22), 0.2);  // bark
  o.p0 = lr.uni(1.2, 2.6);
  beginObj(s, o);
  if (kind < 0.4) {
    o.variant = 1;
    const cv::Vec3f twigs[] = {rgb(0.44, 0.39, 0.33), rgb(0.36, 0.32, 0.29), rgb(0.50, 0.45, 0.38),
                               rgb(0.40, 0.34, 0.33), rgb(0.48, 0.46, 0.41), rgb(0.30, 0.27, 0.24)};
    o.col[0] = lr.jitter(twigs[lr.pick(6)], 0.2);
    const double fork = t.base_W.z() + t.trunk_height + lr.uni(0.0, 0.5) * R;
    s.parts.push_back(cylinder(t.base_W, t.trunk_radius, fork, kTrunk));
    const Vec3 fork_pt(t.base_W.x(), t.base_W.y(), fork);
    const int n = 4 + lr.pick(5);
    const double phase = lr.uni(0, 2 * M_PI);
    for (int i = 0; i < n; ++i) {
      const double a = phase + 2 * M_PI * (i + lr.uni(-0.3, 0.3)) / n;
      const double up = lr.uni(-0.1, 0.7);
      Vec3 dir(std::cos(a), std::sin(a), up);
      Vec3 end = c + 0.78 * R * dir.normalized();
      const double rb = std::max(0.04, t.trunk_radius * lr.uni(0.35, 0.6));
      s.parts.push_back(capsule(fork_pt, end, rb, kTwig));
      // One side branch halfway out.
      const Vec3 mid = fork_pt + 0.55 * (end - fork_pt);
      const double a2 = a + lr.uni(-0.9, 0.9);
      const Vec3 end2 = c + 0.72 * R * Vec3(std::cos(a2), std::sin(a2), lr.uni(0.0, 0.9)).normalized();
      s.parts.push_back(capsule(mid, end2, 0.6 * rb, kTwig));
    }
    s.parts.push_back(porous(c, 0.97 * R, 2, lr.u32(), lr.uni(1.4, 2.6), lr.uni(0.045, 0.1), kTwig));
  } else if (kind < 0.55) {
    o.variant = 2;
    const cv::Vec3f greens[] = {rgb(0.10, 0.20, 0.12), rgb(0.14, 0.24, 0.14), rgb(0.08, 0.16, 0.10),
                                rgb(0.16, 0.22, 0.12)};
    o.col[0] = lr.jitter(greens[lr.pick(4)], 0.15);
    s.parts.push_back(cylinder(t.base_W, t.trunk_radius, c.z(), kTrunk));
    const std::uint32_t seed = lr.u32();
    const double f = lr.uni(1.2, 2.2);
    s.parts.push_back(porous(c + Vec3(0, 0, -0.45 * R), 0.55 * R, 1, seed, f, 0.40, kCanopy));
    s.parts.push_back(porous(c + Vec3(0, 0, 0.1 * R), 0.44 * R, 1, seed + 1, f, 0.40, kCanopy));
    s.parts.push_back(porous(c + Vec3(0, 0, 0.56 * R), 0.32 * R, 1, seed + 2, f, 0.40, kCanopy));
  } else {
    o.variant = 0;
    const cv::Vec3f greens[] = {rgb(0.20, 0.34, 0.12), rgb(0.30, 0.42, 0.16), rgb(0.40, 0.48, 0.20),
                                rgb(0.16, 0.28, 0.12), rgb(0.26, 0.34, 0.14), rgb(0.55, 0.45, 0.18),
                                rgb(0.34, 0.40, 0.22)};
    o.col[0] = lr.jitter(greens[lr.pick(7)], 0.15);
    s.parts.push_back(cylinder(t.base_W, t.trunk_radius, c.z(), kTrunk));
    const double f = lr.uni(0.6, 1.2), thr = lr.uni(0.34, 0.48);
    s.parts.push_back(porous(c + Vec3(0, 0, 0.1 * R), 0.72 * R, 1, lr.u32(), f, thr, kCanopy));
    const int n = 4 + lr.pick(3);
    const double phase = lr.uni(0, 2 * M_PI);
    for (int i = 0; i < n; ++i) {
      const RingLobe l = ringLobe(lr, c, R, phase, i, n);
      s.parts.push_back(porous(l.centre, l.radius, 1, lr.u32(), f, thr, kCanopy));
    }
  }
  endCrown(s, o, t);
}

// Lamp posts with one or two arms and lamp heads, lanterns, utility poles with a crossarm.
void addPoleReal(Scene& s, const Pole& p) {
  LookRng lr(p.look);
  Obj o = obstacleObj(ObstacleClass::Pole, p.id, lr);
  o.real = true;
  const cv::Vec3f kinds[] = {rgb(0.62, 0.61, 0.58), rgb(0.36, 0.27, 0.18), rgb(0.22, 0.24, 0.25),
                             rgb(0.55, 0.56, 0.55), rgb(0.16, 0.26, 0.20), rgb(0.75, 0.75, 0.72)};
  o.col[0] = lr.jitter(kinds[lr.pick(6)], 0.1);
  o.col[3] = lr.jitter(rgb(0.80, 0.80, 0.76), 0.15);  // lamp housings
  o.variant = lr.pick(5);
  beginObj(s, o);
  const double top = p.base_W.z() + p.height;
  s.parts.push_back(cylinder(p.base_W, p.radius, top, kPole));
  double reach = p.radius;
  const double a = lr.uni(0, 2 * M_PI);
  const Vec3 dir(std::cos(a), std::sin(a), 0.0);
  const double arm_r = std::max(0.04, 0.45 * p.radius);
  if (o.variant == 1 || o.variant == 2) {
    const double L = std::min(lr.uni(1.0, 3.2), 0.35 * p.height);
    for (int k = 0; k < (o.variant == 2 ? 2 : 1); ++k) {
      const Vec3 d = k == 0 ? dir : Vec3(-dir);
      const Vec3 a0 = p.base_W + Vec3(0, 0, p.height - 0.5);
      const Vec3 a1 = a0 + d * L + Vec3(0, 0, lr.uni(0.1, 0.5));
      s.parts.push_back(capsule(a0, a1, arm_r, kPole));
      s.parts.push_back(capsule(a1 - d * 0.1, a1 + d * lr.uni(0.35, 0.7), lr.uni(0.12, 0.22), kLampHead));
      reach = std::max(reach, L + 0.8);
    }
  } else if (o.variant == 3) {
    const Vec3 across(-dir.y(), dir.x(), 0.0);
    const double L = lr.uni(0.7, 1.3);
    const Vec3 m = p.base_W + Vec3(0, 0, p.height - 0.4);
    s.parts.push_back(capsule(m - across * L, m + across * L, std::max(0.05, 0.35 * p.radius), kPole));
    reach = std::max(reach, L + 0.1);
  } else if (o.variant == 4) {
    const double lr_ = lr.uni(0.2, 0.4);
    s.parts.push_back(sphere(p.base_W + Vec3(0, 0, p.height - lr_), lr_, kLampHead));
    reach = std::max(reach, lr_);
  }
  standingBounds(o, p.base_W, reach + 0.25, top + 0.6);
  endObj(s, o);
}

void addCarReal(Scene& s, const Car& car) {
  LookRng lr(car.look);
  Obj o;
  o.id = &car.id;
  o.real = true;
  const double h = car.heading_deg * kDegToRad;
  const Vec3 fwd(std::sin(h), std::cos(h), 0.0), side(std::cos(h), -std::sin(h), 0.0);
  if (car.length < 1.2) {  // a person
    const cv::Vec3f clothes[] = {rgb(0.08, 0.08, 0.09), rgb(0.20, 0.20, 0.24), rgb(0.35, 0.30, 0.25),
                                 rgb(0.55, 0.10, 0.10), rgb(0.15, 0.22, 0.45), rgb(0.70, 0.70, 0.68),
                                 rgb(0.45, 0.40, 0.20)};
    o.col[0] = lr.jitter(clothes[lr.pick(7)], 0.1);
    beginObj(s, o);
    const double r = 0.5 * car.width;
    s.parts.push_back(capsule(car.centre_W + Vec3(0, 0, r), car.centre_W + Vec3(0, 0, car.height - r), r, kPerson));
    standingBounds(o, car.centre_W, r, car.centre_W.z() + car.height);
    endObj(s, o);
    return;
  }
  const cv::Vec3f paints[] = {rgb(0.90, 0.90, 0.90), rgb(0.08, 0.08, 0.09), rgb(0.62, 0.63, 0.65),
                              rgb(0.65, 0.08, 0.07), rgb(0.10, 0.20, 0.50), rgb(0.35, 0.36, 0.38),
                              rgb(0.85, 0.85, 0.82), rgb(0.92, 0.75, 0.10), rgb(0.15, 0.35, 0.20),
                              rgb(0.55, 0.45, 0.35)};
  const bool bus = car.length > 8.0;
  if (bus) {
    const cv::Vec3f bus_paints[] = {rgb(0.95, 0.78, 0.08), rgb(0.92, 0.92, 0.90), rgb(0.75, 0.12, 0.10),
                                    rgb(0.12, 0.30, 0.62), rgb(0.15, 0.50, 0.25), rgb(0.95, 0.50, 0.10)};
    o.col[0] = lr.jitter(bus_paints[lr.pick(6)], 0.06);
  } else {
    o.col[0] = lr.jitter(paints[lr.pick(10)], 0.06);
  }
  o.col[1] = rgb(0.06, 0.07, 0.09);
  o.col[2] = lr.pick(2) ? lr.jitter(rgb(0.85, 0.85, 0.84), 0.05) : o.col[0];  // bus roof
  beginObj(s, o);
  if (bus) {
    const std::uint8_t body[6] = {kBusBody, kBusBody, kBusBody, kBusBody, kBusBody, kBusBody};
    const double z0 = 0.3, z1 = car.height;
    addBox(s, car.centre_W + Vec3(0, 0, 0.5 * (z0 + z1)), fwd, side, Vec3::UnitZ(),
           Vec3(0.5 * car.length, 0.5 * car.width, 0.5 * (z1 - z0)), body);
    s.parts.push_back(convexFromLastPlanes(s, 6));
    o.origin = car.centre_W;
    o.ax = fwd;
    o.p0 = car.height;
    o.p1 = car.length;
  } else {
    addCarBoxes(s, car, fwd, side, car.length > 4.9 ? 0.36 : lr.uni(0.24, 0.3));
  }
  standingBounds(o, car.centre_W, 0.5 * std::hypot(car.length, car.width), car.centre_W.z() + car.height);
  endObj(s, o);
}

Scene buildScene(const SceneWorld& w, bool real) {
  Scene s;
  for (const auto& t : w.trees) real ? addTreeReal(s, t) : addTree(s, t);
  for (const auto& p : w.poles) real ? addPoleReal(s, p) : addPole(s, p);
  for (const auto& g : w.signs) addSign(s, g);
  for (const auto& b : w.buildings) addBuilding(s, b, real);
  for (const auto& c : w.cars) real ? addCarReal(s, c) : addCar(s, c);
  return s;
}

// ---- ray intersection -------------------------------------------------------------------------

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  int part = -1;
  int face = -1;
  Vec3 n = Vec3::UnitZ();
};

constexpr double kEps = 1e-6;

// Where the line oc + t d (d a unit vector, oc from the sphere's centre) is inside the sphere of
// radius r: t in [t_in, t_out]; false where it misses.
inline bool sphereSpan(const Vec3& oc, const Vec3& d, double r, double& t_in, double& t_out) {
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  t_in = -b - sq;
  t_out = -b + sq;
  return true;
}

bool hitSphere(const Part& p, const Vec3& o, const Vec3& d, double tmax, Hit& h) {
  double t_in = 0.0, t_out = 0.0;
  if (!sphereSpan(o - p.c, d, p.r, t_in, t_out)) return false;
  const double t = t_in < kEps ? t_out : t_in;
  if (t < kEps || t >= tmax) return false;
  h.t = t;
  h.n = (o + t * d - p.c) / p.r;
  return true;
}

bool hitCylinder(const Part& p, const Vec3& o, const Vec3& d, double tmax, Hit& h) {
  const double ox = o.x() - p.c.x(), oy = o.y() - p.c.y();
  bool found = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-14) {
    const double b = ox * d.x() + oy * d.y();
    const double c = ox * ox + oy * oy - p.r * p.r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > kEps && t < tmax && z >= p.z0 && z <= p.z1) {
        tmax = t;
        h.t = t;
        h.n = Vec3((ox + t * d.x()) / p.r, (oy + t * d.y()) / p.r, 0.0);
        found = true;
      }
    }
  }
  if (std::abs(d.z()) > 1e-14) {
    for (double zc : {p.z1, p.z0}) {
      const double t = (zc - o.z()) / d.z();
      if (t <= kEps || t >= tmax) continue;
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (x * x + y * y <= p.r * p.r) {
        tmax = t;
        h.t = t;
        h.n = Vec3(0, 0, zc == p.z1 ? 1.0 : -1.0);
        found = true;
      }
    }
  }
  return found;
}

bool hitConvex(const Part& p, const std::vector<Plane>& planes, const Vec3& o, const Vec3& d,
               double tmax, Hit& h) {
  double t_near = -std::numeric_limits<double>::infinity(), t_far = tmax;
  int face = -1;
  for (int i = p.first_plane; i < p.first_plane + p.n_planes; ++i) {
    const Plane& pl = planes[static_cast<size_t>(i)];
    const double denom = pl.n.dot(d);
    const double dist = pl.d - pl.n.dot(o);
    if (std::abs(denom) < 1e-14) {
      if (dist < 0.0) return false;
      continue;
    }
    const double t = dist / denom;
    if (denom < 0.0) {
      if (t > t_near) {
        t_near = t;
        face = i;
      }
    } else if (t < t_far) {
      t_far = t;
    }
    if (t_near > t_far) return false;
  }
  if (face < 0 || t_near < kEps || t_near >= tmax) return false;
  h.t = t_near;
  h.face = face;
  h.n = planes[static_cast<size_t>(face)].n;
  return true;
}

// Density of a porous part at q (relative to its centre), > 0 where there is matter.
inline bool porousSolid(const Part& p, const Vec3& q) {
  const float x = static_cast<float>(q.x()) * p.freq, y = static_cast<float>(q.y()) * p.freq,
              z = static_cast<float>(q.z()) * p.freq;
  const float rr = static_cast<float>(q.norm() / p.r);
  if (p.medium == 2) {
    // Twigs: where two noise fields are both near their mid level (the intersection of two
    // families of sheets is a tangle of filaments), thinning towards the crown's edge.
    const float w = p.thr * (1.35f - 0.6f * rr);
    const float a = noise::value3(x, y, z, p.seed) - 0.5f;
    if (std::abs(a) > w) return false;
    const float b = noise::value3(1.3f * x + 17.0f, 1.3f * y, 1.3f * z, p.seed + 5u) - 0.5f;
    return std::abs(b) < w;
  }
  // Foliage: clumps with gaps; sparser towards the edge, so the outline is ragged.
  const float v = 0.65f * noise::value3(x, y, z, p.seed) + 0.35f * noise::value3(3.1f * x, 3.1f * y, 3.1f * z, p.seed + 3u);
  return v > p.thr + 0.3f * rr * rr * rr;
}

// March through a porous sphere: first sample where the medium is solid.
bool hitPorous(const Part& p, const Vec3& o, const Vec3& d, double tmax, Hit& h) {
  const Vec3 oc = o - p.c;
  double t_in = 0.0, t_out = 0.0;
  if (!sphereSpan(oc, d, p.r, t_in, t_out)) return false;
  const double t0 = std::max(t_in, kEps), t1 = std::min(t_out, tmax);
  if (t0 >= t1) return false;
  const double step = p.medium == 2 ? 0.22 : 0.3;
  const int n = std::clamp(static_cast<int>((t1 - t0) / step) + 1, 3, 40);
  const double dt = (t1 - t0) / n;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + (i + 0.5) * dt;
    const Vec3 q = oc + t * d;
    if (porousSolid(p, q)) {
      h.t = t;
      h.n = q / std::max(q.norm(), 1e-9);
      return true;
    }
  }
  return false;
}

// Ray against the capsule (segment c..c2, radius r); d is a unit vector.
bool hitCapsule(const Part& p, const Vec3& o, const Vec3& d, double tmax, Hit& h) {
  const Vec3 ba = p.c2 - p.c, oa = o - p.c;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double a = baba - bard * bard;
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - p.r * p.r * baba;
  double hh = b * b - a * c;
  if (hh < 0.0) return false;
  double y;
  if (a > 1e-12) {
    const double t = (-b - std::sqrt(hh)) / a;
    y = baoa + t * bard;
    if (y > 0.0 && y < baba) {
      if (t <= kEps || t >= tmax) return false;
      h.t = t;
      h.n = (oa + t * d - ba * (y / baba)) / p.r;
      return true;
    }
  } else {
    y = bard > 0.0 ? -1.0 : baba + 1.0;  // along the axis: the first cap on the way
  }
  const Vec3 oc = y <= 0.0 ? oa : Vec3(o - p.c2);
  const double bc = d.dot(oc), cc = oc.dot(oc) - p.r * p.r;
  hh = bc * bc - cc;
  if (hh < 0.0) return false;
  const double t = -bc - std::sqrt(hh);
  if (t <= kEps || t >= tmax) return false;
  h.t = t;
  h.n = (oc + t * d) / p.r;
  return true;
}

// Nearest hit of the ray with an object's parts (before tmax).
bool hitObject(const Scene& s, const Obj& obj, const Vec3& o, const Vec3& d, double tmax, Hit& best) {
  bool any = false;
  for (int k = obj.first_part; k < obj.first_part + obj.n_parts; ++k) {
    const Part& p = s.parts[static_cast<size_t>(k)];
    Hit h;
    bool ok = false;
    switch (p.kind) {
      case Part::Sphere: ok = hitSphere(p, o, d, tmax, h); break;
      case Part::Cylinder: ok = hitCylinder(p, o, d, tmax, h); break;
      case Part::Convex: ok = hitConvex(p, s.planes, o, d, tmax, h); break;
      case Part::Porous: ok = hitPorous(p, o, d, tmax, h); break;
      case Part::Capsule: ok = hitCapsule(p, o, d, tmax, h); break;
    }
    if (ok) {
      tmax = h.t;
      h.part = k;
      best = h;
      any = true;
    }
  }
  return any;
}

// Ray-box slab test used to skip objects cheaply (shadow rays).
bool hitsAabb(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& inv_d) {
  double t0 = 0.0, t1 = 1e30;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv_d[k], b = (hi[k] - o[k]) * inv_d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

// 2D grid over W listing, per cell, the objects whose shadow can fall there.
class ShadowGrid {
 public:
  ShadowGrid(const Scene& s, const Vec3& sun) {
    if (s.objs.empty() || sun.z() <= 0.02) return;
    const double kx = -sun.x() / sun.z(), ky = -sun.y() / sun.z();
    std::vector<std::array<double, 4>> boxes;
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const auto& o : s.objs) {
      const double zt = o.hi.z();
      const double bx0 = std::min(o.lo.x(), o.lo.x() + kx * zt), bx1 = std::max(o.hi.x(), o.hi.x() + kx * zt);
      const double by0 = std::min(o.lo.y(), o.lo.y() + ky * zt), by1 = std::max(o.hi.y(), o.hi.y() + ky * zt);
      boxes.push_back({bx0, by0, bx1, by1});
      x0 = std::min(x0, bx0), y0 = std::min(y0, by0), x1 = std::max(x1, bx1), y1 = std::max(y1, by1);
    }
    cell_ = std::max(2.0, std::max(x1 - x0, y1 - y0) / 256.0);
    x0_ = x0, y0_ = y0;
    nx_ = static_cast<int>((x1 - x0) / cell_) + 1;
    ny_ = static_cast<int>((y1 - y0) / cell_) + 1;
    cells_.assign(static_cast<size_t>(nx_ * ny_), {});
    for (size_t i = 0; i < boxes.size(); ++i) {
      const int cx0 = static_cast<int>((boxes[i][0] - x0) / cell_), cx1 = static_cast<int>((boxes[i][2] - x0) / cell_);
      const int cy0 = static_cast<int>((boxes[i][1] - y0) / cell_), cy1 = static_cast<int>((boxes[i][3] - y0) / cell_);
      for (int y = cy0; y <= cy1; ++y)
        for (int x = cx0; x <= cx1; ++x) cells_[static_cast<size_t>(y * nx_ + x)].push_back(static_cast<int>(i));
    }
  }
  const std::vector<int>* at(double x, double y) const {
    if (cells_.empty()) return nullptr;
    const int cx = static_cast<int>(std::floor((x - x0_) / cell_)), cy = static_cast<int>(std::floor((y - y0_) / cell_));
    if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_) return nullptr;
    return &cells_[static_cast<size_t>(cy * nx_ + cx)];
  }

 private:
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;
};

bool inShadow(const Scene& s, const ShadowGrid& grid, const Vec3& p, const Vec3& sun, const Vec3& inv_sun) {
  const std::vector<int>* cell = grid.at(p.x(), p.y());
  if (!cell) return false;
  for (int i : *cell) {
    const Obj& o = s.objs[static_cast<size_t>(i)];
    if (!hitsAabb(o.lo, o.hi, p, inv_sun)) continue;
    Hit h;
    if (hitObject(s, o, p, sun, 1e30, h)) return true;
  }
  return false;
}

// ---- appearance -------------------------------------------------------------------------------

struct Ground {
  cv::Vec3f grass, dry, soil, asphalt, paint{0.92f, 0.92f, 0.92f};
  std::uint32_t seed = 0;
  double stripe_dir = 0.0, stripe_w = 0.0;  // mowing stripes (0 = none)
  double soil_amount = 0.0;

  explicit Ground(std::uint64_t look) {
    LookRng lr(look);
    const cv::Vec3f grasses[] = {rgb(0.34, 0.46, 0.20), rgb(0.40, 0.50, 0.24), rgb(0.28, 0.42, 0.18),
                                 rgb(0.46, 0.52, 0.28), rgb(0.36, 0.44, 0.22)};
    grass = lr.jitter(grasses[lr.pick(5)], 0.1);
    dry = lr.jitter(rgb(0.58, 0.54, 0.36), 0.1);
    soil = lr.jitter(lr.pick(2) ? rgb(0.46, 0.37, 0.27) : rgb(0.55, 0.47, 0.36), 0.1);
    asphalt = lr.jitter(rgb(0.33, 0.33, 0.34), 0.15);
    seed = lr.u32();
    if (lr.uni(0, 1) < 0.4) {
      stripe_dir = lr.uni(0, M_PI);
      stripe_w = lr.uni(2.0, 6.0);
    }
    soil_amount = lr.uni(0.0, 0.5);
  }
};

cv::Vec3f mix(const cv::Vec3f& a, const cv::Vec3f& b, float t) { return a * (1.0f - t) + b * t; }

cv::Vec3f groundAlbedo(const Ground& g, const SceneWorld& w, double x, double y, float footprint) {
  const auto fx = static_cast<float>(x), fy = static_cast<float>(y);
  const float big = noise::fbm2(fx, fy, 40.0f, 3, footprint, g.seed);
  const float fields = noise::fbm2(fx, fy, 70.0f, 2, footprint, g.seed + 7u);
  const float detail = noise::fbm2(fx, fy, 4.0f, 6, footprint, g.seed + 13u);
  const float hue = noise::fbm2(fx, fy, 12.0f, 2, footprint, g.seed + 17u);
  cv::Vec3f c = mix(g.grass, g.dry, std::clamp((big - 0.45f) * 2.5f, 0.0f, 1.0f));
  const float soil_t = std::clamp((fields - (0.72f - 0.3f * static_cast<float>(g.soil_amount))) * 6.0f, 0.0f, 1.0f);
  c = mix(c, g.soil, soil_t);
  // Patchy hue (clover, weeds, wet spots) at a few metres.
  c = mix(c, c.mul(cv::Vec3f(0.8f, 1.05f, 1.12f)), std::clamp((hue - 0.5f) * 3.0f, -0.6f, 0.6f) + 0.0f);
  float shade = 0.7f + 0.6f * detail;
  // Grass blades / gravel grain below the finest noise octave, for close-up views only.
  if (footprint < 0.1f) {
    const float k = std::clamp((0.1f - footprint) / 0.06f, 0.0f, 1.0f);
    const float grain = noise::unit(noise::hash3(static_cast<std::int32_t>(std::floor(x / 0.05)),
                                                 static_cast<std::int32_t>(std::floor(y / 0.05)), 1, g.seed)) +
                        noise::value2(fx / 0.12f, fy / 0.12f, g.seed + 31u);
    shade *= 1.0f + k * 0.22f * (grain - 1.0f);
  }
  if (g.stripe_w > 0.0) {
    const double s = (x * std::cos(g.stripe_dir) + y * std::sin(g.stripe_dir)) / g.stripe_w;
    shade *= (std::fmod(std::floor(s), 2.0) == 0.0 ? 1.05f : 0.95f) * (1.0f - soil_t) + soil_t;
  }
  c *= shade;
  // Roads on top: asphalt with soft edges, edge lines and a dashed centre line.
  for (const auto& r : w.roads) {
    for (size_t i = 0; i + 1 < r.points_W.size(); ++i) {
      const Eigen::Vector2d a = r.points_W[i], ab = r.points_W[i + 1] - a;
      const double len2 = ab.squaredNorm();
      const Eigen::Vector2d ap(x - a.x(), y - a.y());
      const double s = std::clamp(ap.dot(ab) / len2, 0.0, 1.0);
      const double lat = (ap - s * ab).norm();
      const double half = 0.5 * r.width;
      if (lat > half + 0.4) continue;
      const float edge = static_cast<float>(std::clamp((half + 0.4 - lat) / 0.8, 0.0, 1.0));
      cv::Vec3f asp = g.asphalt * (0.9f + 0.2f * noise::fbm2(fx, fy, 1.5f, 3, footprint, g.seed + 29u));
      if (r.centre_line) {
        const double along = s * std::sqrt(len2);
        const bool dash = std::fmod(along, 9.0) < 4.5 && lat < 0.07 + 0.5 * footprint;
        const bool edge_line = std::abs(lat - (half - 0.35)) < 0.07 + 0.5 * footprint;
        if (dash || edge_line) asp = mix(asp, g.paint, footprint < 0.3f ? 0.9f : 0.5f);
      }
      c = mix(c, asp, edge);
    }
  }
  return c;
}

// ---- real-photo ground -----------------------------------------------------------------------

// Urban and rural ground of the real look: paved plazas (tiles and joints), lawns (green or the
// dead brown of early spring), bare soil, crop rows, snow patches, ponds; roads with sidewalks
// and curbs, lane markings and zebra crossings.
struct GroundReal {
  cv::Vec3f paving, paving2, lawn, soil, snow, water_col, asphalt, sidewalk, paint;
  std::uint32_t seed = 0;
  double paved = 0.4, snow_amount = 0.0, water = 0.0, fields = 0.0, tile = 0.5;
  double sidewalk_w = 3.0, zebra_spacing = 80.0, zebra_phase = 0.0;

  explicit GroundReal(std::uint64_t look) {
    LookRng lr(look ^ 0x6A09E667F3BCC908ull);
    const cv::Vec3f pavings[] = {rgb(0.62, 0.58, 0.52), rgb(0.55, 0.54, 0.52), rgb(0.68, 0.64, 0.58),
                                 rgb(0.50, 0.44, 0.40), rgb(0.60, 0.60, 0.60)};
    paving = lr.jitter(pavings[lr.pick(5)], 0.08);
    paving2 = lr.jitter(pavings[lr.pick(5)], 0.08);
    const cv::Vec3f lawns[] = {rgb(0.34, 0.46, 0.20), rgb(0.40, 0.50, 0.24), rgb(0.45, 0.42, 0.28),
                               rgb(0.50, 0.44, 0.30), rgb(0.42, 0.40, 0.26), rgb(0.30, 0.40, 0.18)};
    lawn = lr.jitter(lawns[lr.pick(6)], 0.1);
    soil = lr.jitter(lr.pick(2) ? rgb(0.42, 0.34, 0.26) : rgb(0.52, 0.45, 0.36), 0.1);
    snow = lr.jitter(rgb(0.90, 0.92, 0.95), 0.04);
    water_col = lr.jitter(lr.pick(2) ? rgb(0.16, 0.22, 0.24) : rgb(0.22, 0.30, 0.28), 0.15);
    asphalt = lr.jitter(rgb(0.30, 0.30, 0.31), 0.2);
    sidewalk = lr.jitter(rgb(0.58, 0.57, 0.55), 0.1);
    paint = lr.jitter(rgb(0.90, 0.90, 0.88), 0.04);
    seed = lr.u32();
    paved = lr.uni(0.15, 0.7);
    snow_amount = lr.uni(0, 1) < 0.35 ? lr.uni(0.1, 0.6) : 0.0;
    water = lr.uni(0, 1) < 0.2 ? lr.uni(0.05, 0.2) : 0.0;
    fields = lr.uni(0, 1) < 0.3 ? lr.uni(0.1, 0.5) : 0.0;
    tile = lr.uni(0.3, 1.2);
    sidewalk_w = lr.uni(1.5, 6.0);
    zebra_spacing = lr.uni(40.0, 160.0);
    zebra_phase = lr.uni(0.0, zebra_spacing);
  }
};

cv::Vec3f groundAlbedoReal(const GroundReal& g, const SceneWorld& w, double x, double y, float footprint) {
  const auto fx = static_cast<float>(x), fy = static_cast<float>(y);
  const float zone = noise::fbm2(fx, fy, 60.0f, 3, footprint, g.seed);
  const float zone2 = noise::fbm2(fx, fy, 22.0f, 2, footprint, g.seed + 7u);
  const float detail = noise::fbm2(fx, fy, 3.0f, 5, footprint, g.seed + 13u);
  cv::Vec3f c;
  const bool paved = zone < 0.5f - 0.5f * static_cast<float>(0.5 - g.paved);
  if (paved) {
    c = mix(g.paving, g.paving2, std::clamp((zone2 - 0.4f) * 3.0f, 0.0f, 1.0f));
    // Paving joints, visible where a pixel is finer than a third of a tile.
    if (footprint < g.tile / 3.0) {
      const double u = x / g.tile - std::floor(x / g.tile), v = y / g.tile - std::floor(y / g.tile);
      const double j = 0.06 + 0.5 * footprint / g.tile;
      if (u < j || v < j) c *= 0.85f;
    }
  } else {
    c = mix(g.lawn, g.soil, std::clamp((zone2 - 0.62f) * 5.0f, 0.0f, 1.0f));
    if (g.fields > 0.0 && zone > 1.0f - static_cast<float>(g.fields)) {
      // Crop rows or ploughed furrows along a direction fixed per world.
      const double s = (x * 0.6 + y * 0.8) / 0.9;
      const float row = static_cast<float>(0.5 + 0.5 * std::sin(s * 2.0 * M_PI));
      const float k = std::clamp(0.45f - footprint, 0.0f, 0.45f) / 0.45f;
      c = mix(g.soil, g.lawn, 0.3f) * (1.0f - 0.2f * k * row);
    }
  }
  c *= 0.78f + 0.44f * detail;
  if (g.water > 0.0) {
    const float wz = noise::fbm2(fx, fy, 90.0f, 2, footprint, g.seed + 33u);
    const float t = std::clamp((wz - (0.85f - static_cast<float>(g.water))) * 12.0f, 0.0f, 1.0f);
    if (t > 0.0f) c = mix(c, g.water_col * (0.9f + 0.2f * noise::fbm2(fx, fy, 5.0f, 2, footprint, g.seed + 35u)), t);
  }
  if (g.snow_amount > 0.0) {
    const float sn = noise::fbm2(fx, fy, 9.0f, 4, footprint, g.seed + 21u);
    const float lim = 1.0f - 0.55f * static_cast<float>(g.snow_amount) + (paved ? 0.15f : 0.0f);
    const float t = std::clamp((sn - lim) * 10.0f, 0.0f, 1.0f);
    c = mix(c, g.snow * (0.92f + 0.08f * detail), t);
  }
  for (const auto& r : w.roads) {
    for (size_t i = 0; i + 1 < r.points_W.size(); ++i) {
      const Eigen::Vector2d a = r.points_W[i], ab = r.points_W[i + 1] - a;
      const double len2 = ab.squaredNorm();
      const Eigen::Vector2d ap(x - a.x(), y - a.y());
      const double s = std::clamp(ap.dot(ab) / len2, 0.0, 1.0);
      const Eigen::Vector2d perp = ap - s * ab;
      const double lat = perp.norm();
      const double half = 0.5 * r.width;
      if (lat > half + g.sidewalk_w) continue;
      if (lat > half) {  // sidewalk with a lighter curb
        cv::Vec3f sw = g.sidewalk * (0.9f + 0.2f * detail);
        if (lat < half + 0.25 + footprint) sw *= 1.15f;
        c = sw;
        continue;
      }
      cv::Vec3f asp = g.asphalt * (0.82f + 0.3f * noise::fbm2(fx, fy, 6.0f, 3, footprint, g.seed + 29u));
      const float line_w = 0.15f;
      const float cover = std::clamp(line_w / std::max(footprint, 1e-3f), 0.0f, 1.0f);
      auto paintAt = [&](double dist, double width) { return std::abs(dist) < 0.5 * width + 0.5 * footprint; };
      const double along = s * std::sqrt(len2);
      // Signed lateral position across the road.
      const double cross = ab.x() * ap.y() - ab.y() * ap.x() > 0 ? lat : -lat;
      bool paint = paintAt(lat - (half - 0.4), line_w);
      if (r.centre_line) {
        const int lanes = std::max(2, static_cast<int>(std::lround(r.width / 3.5)));
        for (int k = 1; k < lanes; ++k) {
          const double pos = -half + r.width * k / lanes;
          const bool centre = 2 * k == lanes;
          const bool dashed = !centre || r.width < 12.0;
          if (paintAt(cross - pos, line_w) && (!dashed || std::fmod(along, 9.0) < 3.0)) paint = true;
        }
      }
      const double zc = std::fmod(along - g.zebra_phase + 1e4 * g.zebra_spacing, g.zebra_spacing);
      if (zc < 4.0 && std::fmod(cross + half + 100.0, 1.2) < 0.6) paint = true;
      if (paint) asp = mix(asp, g.paint, 0.85f * cover + (1.0f - cover) * 0.3f);
      c = asp;
    }
  }
  return c;
}

// Facade of the real look: windows (lit or reflecting at random), frames, balconies, shop fronts
// with signage, brick, concrete panels or glass curtain walls.
cv::Vec3f wallReal(const Obj& o, const Vec3& p, const Vec3& n) {
  const double zrel = p.z() - o.origin.z();
  const bool nx = std::abs(n.x()) > 0.5;
  const double along = nx ? p.y() - o.origin.y() : p.x() - o.origin.x();
  const auto fa = static_cast<float>(along), fz = static_cast<float>(zrel);
  cv::Vec3f base = o.col[0] * (0.92f + 0.16f * noise::value2(fa * 0.3f, fz * 0.3f, o.tex));
  if (o.wall_kind == 6 || o.wall_kind == 7) base *= 0.88f + 0.24f * noise::value2(fa * 4.0f, fz * 8.0f, o.tex + 1u);
  if (o.wall_kind == 8) {
    const double u = std::fmod(std::abs(along), 3.0), v = std::fmod(zrel, o.p1);
    if (u < 0.06 || v < 0.06) base *= 0.8f;
  }
  if (o.wall_kind == 9) {
    const double u = std::fmod(std::abs(along), 1.5), v = std::fmod(zrel, o.p1 * 0.5);
    if (u < 0.08 || v < 0.08) return o.col2[0] * 0.7f;
    return base * (0.75f + 0.5f * noise::value2(fa * 0.15f, fz * 0.15f, o.tex + 2u));
  }
  if (o.variant == 2) return base;
  const double floor_h = o.p1, spacing = o.p0;
  const int fl = static_cast<int>(std::floor(zrel / floor_h));
  const double zr = std::fmod(zrel, floor_h) / floor_h;
  const double ar = std::fmod(std::abs(along), spacing) / spacing;
  if (o.shop_front && fl == 0) {
    if (zr > 0.78 && zr < 0.95) return o.col2[1];
    if (zr > 0.08 && zr < 0.75 && ar > 0.06 && ar < 0.94) return o.col[2] * 1.3f;
    return base;
  }
  if (o.balconies && fl >= 1 && zr < 0.14 && ar > 0.12 && ar < 0.88) return o.col2[0] * 0.85f;
  const bool window_zone = zrel > 0.8 * floor_h * (o.variant == 1 ? 0.3 : 1.0) && zr > 0.3 && zr < 0.8 && ar > 0.27 && ar < 0.73;
  if (!window_zone) return base;
  if (zr < 0.33 || zr > 0.77 || ar < 0.3 || ar > 0.7) return o.col2[0];  // frame
  const auto win = noise::hash3(static_cast<std::int32_t>(std::floor(std::abs(along) / spacing)), fl, nx ? 1 : 2, o.tex);
  return o.col[2] * (0.7f + 0.9f * noise::unit(win) * noise::unit(win * 2654435761u));
}

cv::Vec3f roofReal(const Obj& o, std::uint8_t mat, const Vec3& p) {
  const Vec3 q = p - o.origin;
  const auto px = static_cast<float>(p.x()), py = static_cast<float>(p.y());
  const float weather = 0.85f + 0.3f * noise::value2(px * 0.12f, py * 0.12f, o.tex + 9u);
  if (mat == kGableRoof) {
    const Vec3 across = Vec3::UnitZ().cross(o.ax);
    const double sa = std::abs(q.dot(across)), a = q.dot(o.ax);
    float k = 1.0f;
    if (o.roof_kind == 0) {
      const float row = static_cast<float>(0.5 + 0.5 * std::sin(sa * 2.0 * M_PI / 0.35));
      const auto tile = noise::hash3(static_cast<std::int32_t>(std::floor(a / 0.3)), static_cast<std::int32_t>(std::floor(sa / 0.35)), 3, o.tex);
      k = 0.86f + 0.1f * row + 0.12f * noise::unit(tile);
    } else if (o.roof_kind == 1) {
      k = std::fmod(std::abs(a), o.q0) / o.q0 < 0.1 ? 1.15f : 1.0f;
    } else {
      k = 0.85f + 0.3f * noise::value2(static_cast<float>(a) * 3.0f, static_cast<float>(sa) * 3.0f, o.tex + 4u);
    }
    return o.col[1] * (k * weather);
  }
  const double hx = 0.5 * (o.hi.x() - o.lo.x()), hy = 0.5 * (o.hi.y() - o.lo.y());
  const double edge = std::min(hx - std::abs(q.x()), hy - std::abs(q.y()));
  cv::Vec3f c = o.col[1] * weather;
  if (o.roof_kind == 1) c *= 0.8f + 0.4f * noise::value2(px * 5.0f, py * 5.0f, o.tex + 5u);
  else if (o.roof_kind == 2) c *= std::fmod(std::abs(hx > hy ? q.y() : q.x()), o.q0) / o.q0 < 0.1 ? 1.15f : 1.0f;
  else if (o.roof_kind == 3) c *= noise::value2(px * 0.35f, py * 0.35f, o.tex + 6u) > 0.62f ? 0.72f : 1.0f;
  else c *= 0.92f + 0.16f * noise::value2(px * 1.5f, py * 1.5f, o.tex + 7u);
  if (o.skylights && edge > 1.5) {
    const double u = std::fmod(std::abs(q.x()), o.q1) / o.q1, v = std::fmod(std::abs(q.y()), 0.6 * o.q1) / (0.6 * o.q1);
    if (u > 0.3 && u < 0.7 && v > 0.3 && v < 0.7) return o.col2[2] * (0.6f + 0.6f * weather - 0.3f);
  }
  if (edge < 0.4) c *= 1.2f;
  return c;
}

cv::Vec3f objectAlbedo(const Obj& o, const Part& part, int face, const std::vector<Plane>& planes,
                       const Vec3& p, const Vec3& n) {
  const std::uint8_t mat = part.kind == Part::Convex ? planes[static_cast<size_t>(face)].mat : part.mat;
  const auto px = static_cast<float>(p.x()), py = static_cast<float>(p.y()), pz = static_cast<float>(p.z());
  if (o.real) {
    switch (mat) {
      case kCanopy: {
        // Inner foliage is darker (less sky reaches it).
        const float rr = static_cast<float>(std::min(1.0, (p - part.c).norm() / part.r));
        const auto f = static_cast<float>(o.p0);
        const float fine = noise::value3(px * 4.0f * f, py * 4.0f * f, pz * 4.0f * f, o.tex + 3u);
        return o.col[0] * (0.7f + 0.5f * fine) * (0.5f + 0.5f * rr);
      }
      case kTwig: return o.col[0] * (0.7f + 0.5f * noise::value3(px * 4.0f, py * 4.0f, pz * 4.0f, o.tex));
      case kLampHead: return o.col[3];
      case kPerson: return o.col[0];
      case kBusBody: {
        if (n.z() > 0.5) return o.col[2] * (0.9f + 0.15f * noise::value2(px * 0.8f, py * 0.8f, o.tex));
        const double zr = (p.z() - o.origin.z()) / o.p0;
        return zr > 0.5 && zr < 0.88 ? o.col[1] : o.col[0];
      }
      case kWall: return wallReal(o, p, n);
      case kGableRoof:
      case kFlatRoof: return roofReal(o, mat, p);
      case kFixture: return o.col[3] * ((0.9f + 0.2f * noise::value2(px * 2.0f, py * 2.0f, o.tex + 8u)) * (n.z() > 0.5 ? 1.1f : 0.9f));
      default: break;
    }
  }
  switch (mat) {
    case kCanopy: {
      const auto f = static_cast<float>(o.p0);
      const float clump = noise::value3(px * f, py * f, pz * f, o.tex);
      const float fine = noise::value3(px * 4.0f * f, py * 4.0f * f, pz * 4.0f * f, o.tex + 3u);
      return o.col[0] * (0.55f + 0.6f * clump + 0.25f * fine) * (0.8f + 0.2f * static_cast<float>(n.z()));
    }
    case kTrunk: return o.col[1];
    case kPole: {
      const float streak = noise::value2(px * 3.0f + py * 3.0f, pz * 0.5f, o.tex);
      return o.col[0] * (0.9f + 0.2f * streak);
    }
    case kMetal: return o.col[2];
    case kSignBack: return o.col[2] * 0.9f;
    case kSignFront: {
      const Vec3 q = p - o.origin;
      const double u = std::abs(q.dot(o.ax)) / o.p0, v = std::abs(q.dot(o.ay)) / o.p1;
      const double border = 1.0 - 0.12 / std::max(0.4, std::min(o.p0, o.p1));
      return (u > border || v > border) ? o.col[1] : o.col[0];
    }
    case kWall: {
      if (o.variant == 2) return o.col[0];
      // Windows on a grid in wall coordinates (horizontal position along the wall, height).
      const double along = std::abs(n.x()) > 0.5 ? p.y() : p.x();
      const double floor_h = o.p1, spacing = o.p0;
      const double zr = std::fmod(p.z() - o.origin.z(), floor_h) / floor_h;
      const double ar = std::fmod(std::abs(along - (std::abs(n.x()) > 0.5 ? o.origin.y() : o.origin.x())), spacing) / spacing;
      const bool window = p.z() - o.origin.z() > 0.8 * floor_h * (o.variant == 1 ? 0.3 : 1.0) && zr > 0.3 &&
                          zr < 0.78 && ar > 0.3 && ar < 0.7;
      return window ? o.col[2] : o.col[0];
    }
    case kGableRoof: {
      // Tile rows parallel to the ridge: a slight periodic darkening down the slope.
      const Vec3 q = p - o.origin;
      const Vec3 across = Vec3::UnitZ().cross(o.ax);
      const double s = std::abs(q.dot(across));
      const float row = static_cast<float>(0.5 + 0.5 * std::sin(s * 2.0 * M_PI / 0.35));
      const float grain = noise::value2(static_cast<float>(q.dot(o.ax)) * 2.0f, static_cast<float>(s) * 2.0f, o.tex);
      return o.col[1] * (0.88f + 0.08f * row + 0.12f * grain);
    }
    case kFlatRoof: {
      // Flat roof: gravel noise and a lighter parapet strip along the edge.
      const Vec3 q = p - o.origin;
      const double edge = std::min(std::abs(std::abs(q.x()) - (o.hi.x() - o.lo.x()) * 0.5),
                                   std::abs(std::abs(q.y()) - (o.hi.y() - o.lo.y()) * 0.5));
      const float grain = noise::value2(px * 2.0f, py * 2.0f, o.tex);
      cv::Vec3f c = o.col[1] * (0.9f + 0.2f * grain);
      if (edge < 0.35) c = c * 1.25f;
      return c;
    }
    case kCarBody: return o.col[0];
    case kCarGlass: return o.col[1];
    case kFixture: return o.col[3];
    case kTwig: return o.col[0];
    case kBusBody: case kPerson: return o.col[0];
    case kLampHead: return o.col[3];
  }
  return cv::Vec3f(0.5f, 0.5f, 0.5f);
}

}  // namespace

RenderConfig randomRenderConfig(std::mt19937_64& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  RenderConfig c;
  c.sun_azimuth_deg = uni(0.0, 360.0);
  c.sun_elevation_deg = uni(25.0, 75.0);
  c.ambient = uni(0.28, 0.55);
  c.exposure = uni(0.8, 1.15);
  c.white_balance = cv::Vec3d(uni(0.92, 1.08), uni(0.96, 1.04), uni(0.92, 1.08));
  c.haze_visibility_m = uni(400.0, 3000.0);
  c.blur_sigma_px = uni(0.0, 1.0) < 0.5 ? 0.0 : uni(0.3, 1.1);
  c.noise_sigma = uni(0.0, 5.0);
  c.vignetting = uni(0.0, 0.3);
  return c;
}

RenderConfig randomRealRenderConfig(std::mt19937_64& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  RenderConfig c;
  c.realistic = true;
  const bool overcast = uni(0, 1) < 0.45;
  c.sun_azimuth_deg = uni(0.0, 360.0);
  c.sun_elevation_deg = uni(15.0, 65.0);
  c.sun_intensity = overcast ? uni(0.1, 0.45) : uni(0.8, 1.1);
  c.ambient = overcast ? uni(0.6, 0.95) : uni(0.28, 0.55);
  c.exposure = uni(0.75, 1.25);
  c.white_balance = cv::Vec3d(uni(0.85, 1.15), uni(0.93, 1.07), uni(0.85, 1.15));
  c.haze_visibility_m = uni(250.0, 2500.0);
  c.blur_sigma_px = uni(0.0, 1.0) < 0.5 ? 0.0 : uni(0.3, 1.4);
  c.noise_sigma = uni(0.0, 7.0);
  c.vignetting = uni(0.0, 0.35);
  return c;
}

RenderedFrame render(const SceneWorld& world, const CameraIntrinsics& K_in, const Transform& T_W_C,
                     const RenderConfig& cfg, std::uint64_t seed) {
  K_in.validate();
  if (cfg.supersample < 1 || cfg.supersample > 4)
    throw std::invalid_argument("render: supersample must be 1..4");
  const Vec3 o = T_W_C.translation();
  if (!(o.z() > world.groundHeight(o.x(), o.y()))) throw std::invalid_argument("render: the camera must be above the ground (z > 0)");
  const Vec3 ground_n = Vec3(-world.ground_slope.x(), -world.ground_slope.y(), 1.0).normalized();
  const Eigen::Matrix3d R = T_W_C.linear();
  const int ss = cfg.supersample;
  const int W = K_in.width * ss, H = K_in.height * ss;
  const double fx = K_in.fx * ss, fy = K_in.fy * ss, cx = K_in.cx * ss, cy = K_in.cy * ss;

  const Scene scene = buildScene(world, cfg.realistic);
  const Ground ground(world.ground_look);
  const GroundReal ground_real(world.ground_look);
  const double az = cfg.sun_azimuth_deg * kDegToRad, el = std::clamp(cfg.sun_elevation_deg, 1.0, 90.0) * kDegToRad;
  const Vec3 sun(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
  const Vec3 inv_sun(1.0 / (std::abs(sun.x()) > 1e-12 ? sun.x() : 1e-12),
                     1.0 / (std::abs(sun.y()) > 1e-12 ? sun.y() : 1e-12), 1.0 / sun.z());
  const ShadowGrid grid(scene, sun);

  auto rayDir = [&](int u, int v) {
    return Vec3(R * Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0)).normalized();
  };

  const size_t N = static_cast<size_t>(W) * static_cast<size_t>(H);
  std::vector<float> depth(N);
  std::vector<std::int32_t> id(N, -1);
  std::vector<std::int32_t> part(N, -1);
  std::vector<std::int32_t> face(N, -1);
  std::vector<cv::Vec3f> normal(N, cv::Vec3f(0, 0, 1));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Vec3 d = rayDir(u, v);
      // The ground plane z = s . (x, y) through the origin (z = 0 when flat).
      const double dz = d.z() - world.ground_slope.dot(d.head<2>());
      depth[static_cast<size_t>(v) * W + u] = dz < -1e-9 ? static_cast<float>(-(o.z() - world.groundHeight(o.x(), o.y())) / dz) : kInf;
    }

  // Objects: ray-cast only the pixels inside each object's projected bounds. Pixels up to a
  // quarter image outside the frame are cast too (hit count only) to measure truncation.
  const size_t n_obj = scene.objs.size();
  std::vector<long> unoccluded_in(n_obj, 0), unoccluded_all(n_obj, 0);
  const Transform T_C_W = T_W_C.inverse();
  const int mx = W / 4, my = H / 4;
  for (size_t i = 0; i < n_obj; ++i) {
    const Obj& obj = scene.objs[i];
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    bool behind = false;
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner((k & 1) ? obj.hi.x() : obj.lo.x(), (k & 2) ? obj.hi.y() : obj.lo.y(),
                        (k & 4) ? obj.hi.z() : obj.lo.z());
      const Vec3 pc = T_C_W * corner;
      if (pc.z() < 0.05) {
        behind = true;
        break;
      }
      const double u = fx * pc.x() / pc.z() + cx, v = fy * pc.y() / pc.z() + cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    int iu0, iu1, iv0, iv1;
    if (behind) {
      iu0 = 0, iv0 = 0, iu1 = W - 1, iv1 = H - 1;
    } else {
      iu0 = static_cast<int>(std::max<double>(-mx, std::floor(u0) - 1));
      iv0 = static_cast<int>(std::max<double>(-my, std::floor(v0) - 1));
      iu1 = static_cast<int>(std::min<double>(W - 1 + mx, std::ceil(u1) + 1));
      iv1 = static_cast<int>(std::min<double>(H - 1 + my, std::ceil(v1) + 1));
    }
    for (int v = iv0; v <= iv1; ++v) {
      for (int u = iu0; u <= iu1; ++u) {
        const Vec3 d = rayDir(u, v);
        Hit h;
        if (!hitObject(scene, obj, o, d, 1e30, h)) continue;
        ++unoccluded_all[i];
        if (u < 0 || v < 0 || u >= W || v >= H) continue;
        ++unoccluded_in[i];
        const size_t idx = static_cast<size_t>(v) * W + u;
        if (h.t < depth[idx]) {
          depth[idx] = static_cast<float>(h.t);
          id[idx] = static_cast<std::int32_t>(i);
          part[idx] = h.part;
          face[idx] = h.face;
          normal[idx] = cv::Vec3f(static_cast<float>(h.n.x()), static_cast<float>(h.n.y()), static_cast<float>(h.n.z()));
        }
      }
    }
  }

  // Shading.
  const cv::Vec3f sun_col = rgb(1.0, 0.97, 0.90);
  const cv::Vec3f sky_col = rgb(0.80, 0.88, 1.0);
  const cv::Vec3f haze_col = rgb(0.78, 0.82, 0.88);
  const cv::Vec3f sky_top = rgb(0.45, 0.62, 0.88);
  const float ambient = static_cast<float>(cfg.ambient);
  cv::Mat linear(H, W, CV_32FC3);
  // Rows are independent, so they may be shaded by several threads (same bytes for any count).
  auto shadeRows = [&](int v_begin, int v_end) {
  for (int v = v_begin; v < v_end; ++v) {
    auto* row = linear.ptr<cv::Vec3f>(v);
    for (int u = 0; u < W; ++u) {
      const size_t idx = static_cast<size_t>(v) * W + u;
      const Vec3 d = rayDir(u, v);
      const float t = depth[idx];
      if (!std::isfinite(t)) {
        row[u] = mix(haze_col, sky_top, static_cast<float>(std::clamp(d.z() * 3.0, 0.0, 1.0)));
        continue;
      }
      const Vec3 p = o + static_cast<double>(t) * d;
      Vec3 n;
      cv::Vec3f albedo;
      if (id[idx] < 0) {
        n = ground_n;
        const float footprint = static_cast<float>(t / fx / std::max(0.15, -d.z()));
        albedo = cfg.realistic ? groundAlbedoReal(ground_real, world, p.x(), p.y(), footprint)
                               : groundAlbedo(ground, world, p.x(), p.y(), footprint);
      } else {
        const Obj& obj = scene.objs[static_cast<size_t>(id[idx])];
        const cv::Vec3f& nf = normal[idx];
        n = Vec3(nf[0], nf[1], nf[2]);
        albedo = objectAlbedo(obj, scene.parts[static_cast<size_t>(part[idx])], face[idx], scene.planes, p, n);
      }
      double lambert = std::max(0.0, n.dot(sun));
      if (lambert > 0.0 && inShadow(scene, grid, p + n * 0.02, sun, inv_sun)) lambert = 0.0;
      const float sky = ambient * static_cast<float>(0.65 + 0.35 * n.z());
      cv::Vec3f c = albedo.mul(sun_col * static_cast<float>(lambert * cfg.sun_intensity) + sky_col * sky);
      const float haze = 1.0f - std::exp(-t / static_cast<float>(cfg.haze_visibility_m));
      row[u] = mix(c, haze_col, haze);
    }
  }
  };
  const int n_threads = std::clamp(cfg.threads, 1, std::max(1, H / 16));
  if (n_threads == 1) {
    shadeRows(0, H);
  } else {
    std::vector<std::thread> pool;
    for (int k = 0; k < n_threads; ++k) pool.emplace_back(shadeRows, H * k / n_threads, H * (k + 1) / n_threads);
    for (auto& th : pool) th.join();
  }

  if (ss > 1) cv::resize(linear, linear, cv::Size(K_in.width, K_in.height), 0, 0, cv::INTER_AREA);
  if (cfg.blur_sigma_px > 0.0) cv::GaussianBlur(linear, linear, cv::Size(0, 0), cfg.blur_sigma_px);

  // Exposure, white balance, vignetting and sensor noise, then 8 bits.
  RenderedFrame out;
  out.bgr.create(K_in.height, K_in.width, CV_8UC3);
  const auto nseed = static_cast<std::uint32_t>(seed ^ (seed >> 32));
  const double diag2 = 0.25 * (K_in.width * K_in.width + K_in.height * K_in.height);
  for (int v = 0; v < K_in.height; ++v) {
    const auto* src = linear.ptr<cv::Vec3f>(v);
    auto* dst = out.bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < K_in.width; ++u) {
      const double r2 = ((u - 0.5 * K_in.width) * (u - 0.5 * K_in.width) + (v - 0.5 * K_in.height) * (v - 0.5 * K_in.height)) / diag2;
      const double gain = 255.0 * cfg.exposure * (1.0 - cfg.vignetting * r2);
      for (int ch = 0; ch < 3; ++ch) {
        double val = src[u][ch] * gain * cfg.white_balance[ch];
        if (cfg.noise_sigma > 0.0) {
          const std::uint32_t hsh = noise::hash3(u, v, ch, nseed);
          // Sum of 3 uniforms: near-Gaussian with unit variance after scaling.
          const float g = (noise::unit(hsh) + noise::unit(hsh * 747796405u + 2891336453u) +
                           noise::unit(noise::hash3(v, u, ch + 7, nseed)) - 1.5f) * 2.0f;
          val += cfg.noise_sigma * g;
        }
        dst[u][ch] = static_cast<std::uint8_t>(std::clamp(std::lround(val), 0L, 255L));
      }
    }
  }

  // Ground truth from the id buffer.
  std::vector<int> bu0(n_obj, W), bv0(n_obj, H), bu1(n_obj, -1), bv1(n_obj, -1);
  std::vector<long> count(n_obj, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int i = id[static_cast<size_t>(v) * W + u];
      if (i < 0) continue;
      ++count[static_cast<size_t>(i)];
      bu0[static_cast<size_t>(i)] = std::min(bu0[static_cast<size_t>(i)], u);
      bu1[static_cast<size_t>(i)] = std::max(bu1[static_cast<size_t>(i)], u);
      bv0[static_cast<size_t>(i)] = std::min(bv0[static_cast<size_t>(i)], v);
      bv1[static_cast<size_t>(i)] = std::max(bv1[static_cast<size_t>(i)], v);
    }
  for (size_t i = 0; i < n_obj; ++i) {
    const Obj& obj = scene.objs[i];
    if (obj.cls < 0 || count[i] == 0) continue;
    GtBox b;
    b.cls = static_cast<ObstacleClass>(obj.cls);
    b.object_id = *obj.id;
    b.box_px = cv::Rect2d(static_cast<double>(bu0[i]) / ss, static_cast<double>(bv0[i]) / ss,
                          static_cast<double>(bu1[i] + 1 - bu0[i]) / ss, static_cast<double>(bv1[i] + 1 - bv0[i]) / ss);
    b.visible_pixels = static_cast<int>(count[i] / (ss * ss));
    b.visible_fraction = static_cast<double>(count[i]) / static_cast<double>(std::max(1L, unoccluded_in[i]));
    const double in_image = static_cast<double>(unoccluded_in[i]) / static_cast<double>(std::max(1L, unoccluded_all[i]));
    const bool tiny = b.box_px.width < cfg.min_box_side_px && b.box_px.height < cfg.min_box_side_px;
    const bool keep = !tiny && b.visible_pixels >= cfg.min_visible_pixels &&
                      b.visible_fraction >= cfg.min_visible_fraction && in_image >= cfg.min_in_image_fraction;
    (keep ? out.boxes : out.dropped).push_back(b);
  }
  return out;
}

}  // namespace gapf::scene

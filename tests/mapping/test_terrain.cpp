// Terrain (terrain.hpp): the ray search of the interface against a known plane, DemTerrain over
// GeoTIFFs written here with GDAL (geographic and UTM, with nodata), its refusals, and lifting
// over a slope: a column's foot and top come back where they are, on flat ground they do not.
#include "gapf/common/camera.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/geo.hpp"
#include "gapf/mapping/lifting.hpp"
#include "gapf/mapping/terrain.hpp"
#include "temp_dir_test.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <memory>

namespace fs = std::filesystem;
using namespace gapf;
using namespace gapf::mapping;

namespace {

constexpr double kLat = 47.397742, kLon = 8.545594, kAlt = 488.0;

// z = a x + b y + c in W: an independent terrain through the interface's default ray search.
class PlaneTerrain : public Terrain {
 public:
  PlaneTerrain(double a, double b, double c) : a_(a), b_(b), c_(c) {}
  std::optional<double> heightAt(double x, double y) const override {
    if (std::abs(x) > 500 || std::abs(y) > 500) return std::nullopt;
    return a_ * x + b_ * y + c_;
  }
  double minHeight() const override { return c_ - 500 * (std::abs(a_) + std::abs(b_)); }
  double maxHeight() const override { return c_ + 500 * (std::abs(a_) + std::abs(b_)); }
  TerrainInfo info() const override { return {}; }

 private:
  double a_, b_, c_;
};

class TerrainTest : public gapf::testing::TempDirTest {
 protected:
  TerrainTest() : TempDirTest("gapf-terrain-") { GDALAllRegister(); }

  // A GeoTIFF of `height(x, y)` (W metres around the home point) on a grid in `epsg`, pixel `px`
  // CRS units, `n` x `n` pixels centred on the home point; cells where `hole` holds are nodata.
  fs::path writeDem(const std::string& name, int epsg, double px, int n, const std::function<double(double, double)>& height,
                    const std::function<bool(double, double)>& hole = {}) {
    OGRSpatialReference srs, wgs;
    EXPECT_EQ(srs.importFromEPSG(epsg), OGRERR_NONE);
    wgs.SetWellKnownGeogCS("WGS84");
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> to(OGRCreateCoordinateTransformation(&wgs, &srs)), back(OGRCreateCoordinateTransformation(&srs, &wgs));
    double x0 = kLon, y0 = kLat;
    to->Transform(1, &x0, &y0);
    const GeoFrame geo(kLat, kLon, kAlt);
    std::vector<float> z(static_cast<size_t>(n * n));
    const double west = x0 - 0.5 * n * px, north = y0 + 0.5 * n * px;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        double X = west + (i + 0.5) * px, Y = north - (j + 0.5) * px;
        back->Transform(1, &X, &Y);
        const Vec3 p = geo.toEnu({Y, X, kAlt, AltitudeRef::Absolute});
        z[static_cast<size_t>(j * n + i)] = hole && hole(p.x(), p.y()) ? -9999.f : static_cast<float>(kAlt + height(p.x(), p.y()));
      }
    const fs::path file = dir_ / name;
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(file.c_str(), n, n, 1, GDT_Float32, nullptr);
    double gt[6] = {west, px, 0, north, 0, -px};
    ds->SetGeoTransform(gt);
    ds->SetSpatialRef(&srs);
    ds->GetRasterBand(1)->SetNoDataValue(-9999.0);
    EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, n, n, z.data(), n, n, GDT_Float32, 0, 0), CE_None);
    GDALClose(ds);
    return file;
  }
};

Eigen::AlignedBox2d around(double r) { return Eigen::AlignedBox2d(Eigen::Vector2d(-r, -r), Eigen::Vector2d(r, r)); }

}  // namespace

TEST(Terrain, FlatRaySearchIsTheClosedForm) {
  const FlatTerrain flat(2.0);
  const auto p = flat.intersect(Vec3(1, 2, 50), Vec3(0.3, -0.1, -1.0), 1e9);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->z(), 2.0, 1e-12);
  EXPECT_NEAR(p->x(), 1 + 0.3 * 48, 1e-12);
  EXPECT_FALSE(flat.intersect(Vec3(0, 0, 50), Vec3(0, 0, 1), 1e9));   // pointing up
  EXPECT_FALSE(flat.intersect(Vec3(0, 0, 50), Vec3(1, 0, -1), 10.0));  // beyond max_s
  EXPECT_TRUE(flat.isFlat());
}

TEST(Terrain, RaySearchFindsWhereARayMeetsASlope) {
  const PlaneTerrain plane(0.15, -0.08, 1.0);
  for (const Vec3& d : {Vec3(0, 0, -1), Vec3(0.4, 0.2, -1), Vec3(-0.9, 0.3, -0.5), Vec3(2.0, -1.0, -0.3)}) {
    const Vec3 c(3, -4, 80);
    const auto p = plane.intersect(c, d, 1e9);
    ASSERT_TRUE(p) << d.transpose();
    EXPECT_NEAR(p->z(), 0.15 * p->x() - 0.08 * p->y() + 1.0, 1e-5);
    EXPECT_NEAR(((*p - c).normalized() - d.normalized()).norm(), 0.0, 1e-9);  // on the ray
  }
  bool left = false;
  EXPECT_FALSE(plane.intersect(Vec3(490, 0, 80), Vec3(1, 0, -0.01), 1e9, &left));  // leaves the data first
  EXPECT_TRUE(left);
}

TEST_F(TerrainTest, DemInUtmIsSampledBilinearlyAndRelativeToTheTakeOff) {
  const auto plane = [](double x, double y) { return 0.1 * x - 0.05 * y; };
  const fs::path file = writeDem("utm.tif", 32632, 2.0, 200, plane);
  const DemTerrain dem(file, GeoFrame(kLat, kLon, kAlt), around(100));
  EXPECT_NE(dem.info().crs.find("UTM zone 32N"), std::string::npos) << dem.info().crs;
  EXPECT_NEAR(dem.info().origin_height_m, kAlt, 0.01);
  double worst = 0;
  for (double x = -90; x <= 90; x += 7.3)
    for (double y = -90; y <= 90; y += 11.1) {
      const auto z = dem.heightAt(x, y);
      ASSERT_TRUE(z) << x << " " << y;
      worst = std::max(worst, std::abs(*z - plane(x, y)));
    }
  // A plane in W is a plane in UTM to well below a centimetre over 200 m; bilinear keeps it.
  EXPECT_LT(worst, 0.01);
  EXPECT_FALSE(dem.heightAt(400, 0));  // outside the raster
  const auto p = dem.intersect(Vec3(10, 20, 100), Vec3(0.3, 0.2, -1), 1e9);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->z(), plane(p->x(), p->y()), 0.01);
}

TEST_F(TerrainTest, GeographicDemAndNodataHoles) {
  const auto bump = [](double x, double y) { return 5.0 * std::exp(-(x * x + y * y) / 800.0); };
  // 4326: pixels of 1e-4 deg (about 7.5 x 11 m here).
  const fs::path file = writeDem("geo.tif", 4326, 1e-4, 60, bump, [](double x, double) { return x > 60; });
  const DemTerrain dem(file, GeoFrame(kLat, kLon, kAlt), around(150));
  EXPECT_NEAR(*dem.heightAt(0, 0), 0.0, 1e-9);  // W's origin is z = 0 by definition
  EXPECT_NEAR(*dem.absoluteHeightAt(0, 0), kAlt + 5.0, 0.5);  // bilinear between 7.5 x 11 m cells cuts the peak a little
  EXPECT_NEAR(*dem.heightAt(30, 0) - *dem.heightAt(0, 0), bump(30, 0) - bump(0, 0), 0.5);
  EXPECT_FALSE(dem.heightAt(80, 0));  // nodata
  EXPECT_LT(dem.minHeight(), -4.0);
}

TEST_F(TerrainTest, RefusalsNameTheFile) {
  const auto flat = [](double, double) { return 0.0; };
  const fs::path small = writeDem("small.tif", 32632, 2.0, 20, flat);
  auto message = [&](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // The take-off point 5 km from the DEM.
  std::string m = message([&] { DemTerrain(small, GeoFrame(kLat + 0.05, kLon, kAlt), around(50)); });
  EXPECT_NE(m.find("small.tif"), std::string::npos) << m;
  EXPECT_NE(m.find("does not cover"), std::string::npos) << m;
  // A hole under the origin.
  const fs::path holed = writeDem("holed.tif", 32632, 2.0, 50, flat, [](double x, double y) { return std::hypot(x, y) < 5; });
  m = message([&] { DemTerrain(holed, GeoFrame(kLat, kLon, kAlt), around(20)); });
  EXPECT_NE(m.find("holed.tif"), std::string::npos) << m;
  EXPECT_NE(m.find("origin"), std::string::npos) << m;
  // Not a raster; no georeference.
  std::ofstream(dir_ / "junk.tif") << "junk";
  m = message([&] { DemTerrain(dir_ / "junk.tif", GeoFrame(kLat, kLon, kAlt), around(20)); });
  EXPECT_NE(m.find("junk.tif"), std::string::npos) << m;
  EXPECT_NE(m.find("GDAL"), std::string::npos) << m;
  {
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create((dir_ / "bare.tif").c_str(), 4, 4, 1, GDT_Float32, nullptr);
    GDALClose(ds);
  }
  m = message([&] { DemTerrain(dir_ / "bare.tif", GeoFrame(kLat, kLon, kAlt), around(20)); });
  EXPECT_NE(m.find("georeference"), std::string::npos) << m;
  // Coverage of a point.
  const DemTerrain dem(small, GeoFrame(kLat, kLon, kAlt), around(10));
  m = message([&] { requireTerrainCovers(dem, small.string(), Vec3(300, 0, 50), "the camera of DJI_0007.JPG"); });
  EXPECT_NE(m.find("DJI_0007.JPG"), std::string::npos) << m;
  EXPECT_NE(m.find("small.tif"), std::string::npos) << m;
}

TEST_F(TerrainTest, LiftingOverASlopeFindsTheFootAndTopWhereFlatGroundCannot) {
  const auto plane = [](double x, double y) { return 0.12 * x + 0.05 * y; };
  const auto dem = std::make_shared<DemTerrain>(writeDem("slope.tif", 32632, 1.0, 300, plane), GeoFrame(kLat, kLon, kAlt), around(140));
  CameraIntrinsics k;
  k.width = 960, k.height = 540, k.fx = k.fy = 700, k.cx = 480, k.cy = 270;
  const Transform T_W_C = cameraPose(Vec3(0, -40, 40), 0.0, -45.0, 0.0);
  // A pole 10 m high on the slope ahead of the camera.
  gapf::Obstacle pole;
  pole.shape = gapf::Shape::Column;
  pole.cls = ObstacleClass::Pole;
  pole.radius = 0.3;
  pole.height = 10.0;
  pole.p_W = Vec3(25, 5, plane(25, 5));
  const auto box = projectedBox(pole, k, T_W_C);
  ASSERT_TRUE(box);
  const Detection2D d{box->x1, box->y1, box->x2, box->y2, ObstacleClass::Pole, 0.9};
  const auto on_dem = Lifter(k, {}, dem).lift(d, T_W_C);
  const auto on_flat = Lifter(k, {}).lift(d, T_W_C);
  ASSERT_TRUE(on_dem.observation) << on_dem.rejected;
  ASSERT_TRUE(on_flat.observation) << on_flat.rejected;
  const auto& a = *on_dem.observation;
  EXPECT_LT((a.foot_W - pole.p_W).norm(), 0.1) << a.foot_W.transpose();
  EXPECT_NEAR(a.height, 10.0, 0.2);
  const auto& b = *on_flat.observation;
  EXPECT_GT((b.foot_W - pole.p_W).head<2>().norm(), 2.0);  // flat ground puts the foot metres off
}

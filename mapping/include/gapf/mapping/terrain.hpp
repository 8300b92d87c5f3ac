#pragma once
// The ground under W (README "Terrain"): flat at the take-off height (z = 0, the default), or a
// digital elevation model read with GDAL. Lifting intersects foot rays with it, fusion's obstacles
// stand on it, and gapf run takes the planning volume's floor from it.
#include "gapf/common/frames.hpp"
#include "gapf/mapping/geo.hpp"

#include <Eigen/Geometry>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace gapf::mapping {

// What path.json records about the ground model.
struct TerrainInfo {
  std::string model;  // "flat" or "dem"
  std::string file;   // the DEM
  std::string crs;    // the DEM's CRS name (GDAL/OGR)
  int width_px = 0, height_px = 0;
  double pixel_size_x = 0, pixel_size_y = 0;  // in the DEM's CRS units
  double origin_height_m = 0;  // the DEM's value under W's origin (its z = 0)
  double min_z_m = 0, max_z_m = 0;  // over the part read, in W
};

class Terrain {
 public:
  virtual ~Terrain() = default;
  // The ground's height z in W under (x, y); std::nullopt where the terrain has no data.
  virtual std::optional<double> heightAt(double x, double y) const = 0;
  // Bounds of heightAt over the terrain's data (the ray search needs no more).
  virtual double minHeight() const = 0;
  virtual double maxHeight() const = 0;
  virtual bool isFlat() const { return false; }
  virtual TerrainInfo info() const = 0;
  // Where the ray p + s d (s > 0; d need not be unit length) first meets the ground, for s up to
  // max_s; std::nullopt when it does not within max_s, or leaves the terrain's data before.
  // The default marches in steps of `stepHint()` metres along the ray between the heights of
  // maxHeight() and minHeight(), then bisects the step where it crossed. `left_data` (if given)
  // says whether a miss was the ray leaving the data.
  virtual std::optional<Vec3> intersect(const Vec3& p, const Vec3& d, double max_s, bool* left_data = nullptr) const;

 protected:
  virtual double stepHint() const { return 0.5; }
};

// Flat ground at z (the take-off height unless told otherwise).
class FlatTerrain final : public Terrain {
 public:
  explicit FlatTerrain(double z = 0.0) : z_(z) {}
  std::optional<double> heightAt(double, double) const override { return z_; }
  double minHeight() const override { return z_; }
  double maxHeight() const override { return z_; }
  bool isFlat() const override { return true; }
  TerrainInfo info() const override;
  std::optional<Vec3> intersect(const Vec3& p, const Vec3& d, double max_s, bool* left_data = nullptr) const override;

 private:
  double z_;
};

// A DEM read with GDAL (GeoTIFF or any raster GDAL opens; band 1; its nodata value honoured),
// sampled bilinearly between pixel centres. W points go to WGS84 through `geo` and on to the
// DEM's CRS with OGRCoordinateTransformation. Heights are taken relative to the DEM's value under
// W's origin, the take-off point, whose ground is z = 0 (relative altitudes are above it; a fixed
// offset between the DEM's datum and the GPS altitudes cancels). Only the part of the raster
// over `region_W` (x, y in W) is read.
//
// Throws gapf::InputError naming the file: GDAL cannot open it, no georeference or CRS, no
// transformation from WGS84 to its CRS, `region_W` outside the raster, no data under W's origin.
class DemTerrain final : public Terrain {
 public:
  DemTerrain(const std::filesystem::path& file, const GeoFrame& geo, const Eigen::AlignedBox2d& region_W);
  ~DemTerrain() override;
  DemTerrain(const DemTerrain&) = delete;
  DemTerrain& operator=(const DemTerrain&) = delete;

  std::optional<double> heightAt(double x, double y) const override;
  double minHeight() const override;
  double maxHeight() const override;
  TerrainInfo info() const override;
  // The DEM's absolute value under a W point (no offset), for checks.
  std::optional<double> absoluteHeightAt(double x, double y) const;

 protected:
  double stepHint() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws gapf::InputError naming `file` and the point when the terrain has no data under one of
// the given W points (`what` names them: "the camera of DJI_0001.JPG", "the start").
void requireTerrainCovers(const Terrain& t, const std::string& file, const Vec3& p_W, const std::string& what);

// The lowest ground under the axis-aligned footprint [lo, hi] (corners, centre and a grid of
// `samples` x `samples`); std::nullopt when none of those points has data.
std::optional<double> lowestGroundUnder(const Terrain& t, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int samples = 5);

}  // namespace gapf::mapping

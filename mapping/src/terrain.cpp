#include "gapf/mapping/terrain.hpp"

#include "gapf/common/input_error.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <vector>

namespace gapf::mapping {

std::optional<Vec3> Terrain::intersect(const Vec3& p, const Vec3& d, double max_s, bool* left_data) const {
  if (left_data) *left_data = false;
  if (!(d.z() < 0.0) || !p.allFinite()) return std::nullopt;
  // The ray cannot meet the ground above maxHeight() nor pass below minHeight().
  const double s_top = std::max(0.0, (p.z() - maxHeight()) / -d.z());
  const double s_end = std::min(max_s, (p.z() - minHeight()) / -d.z() + 1e-9);
  if (s_top > s_end) return std::nullopt;
  const double step = stepHint() / d.norm();
  auto f = [&](double s) -> std::optional<double> {
    const Vec3 q = p + s * d;
    const auto h = heightAt(q.x(), q.y());
    if (!h) return std::nullopt;
    return q.z() - *h;  // > 0 above the ground
  };
  double s0 = s_top;
  auto f0 = f(s0);
  if (!f0) {
    if (left_data) *left_data = true;
    return std::nullopt;
  }
  if (*f0 <= 0.0) return s0 > 0.0 ? std::optional<Vec3>(p + s0 * d) : std::nullopt;  // p under the ground
  while (s0 < s_end) {
    const double s1 = std::min(s_end, s0 + step);
    const auto f1 = f(s1);
    if (!f1) {
      if (left_data) *left_data = true;
      return std::nullopt;
    }
    if (*f1 <= 0.0) {
      double lo = s0, hi = s1;  // f(lo) > 0 >= f(hi)
      for (int i = 0; i < 60 && (hi - lo) * d.norm() > 1e-6; ++i) {
        const double mid = 0.5 * (lo + hi);
        const auto fm = f(mid);
        if (!fm) break;  // inside a cell whose corners have data: cannot happen between two valid samples' cells
        (*fm > 0.0 ? lo : hi) = mid;
      }
      return p + hi * d;
    }
    s0 = s1;
  }
  return std::nullopt;
}

TerrainInfo FlatTerrain::info() const {
  TerrainInfo i;
  i.model = "flat";
  i.min_z_m = i.max_z_m = z_;
  return i;
}

std::optional<Vec3> FlatTerrain::intersect(const Vec3& p, const Vec3& d, double max_s, bool* left_data) const {
  if (left_data) *left_data = false;
  if (!(d.z() < 0.0)) return std::nullopt;
  const double s = (z_ - p.z()) / d.z();
  if (!(s > 0.0) || s > max_s) return std::nullopt;
  return Vec3(p + s * d);
}

struct DemTerrain::Impl {
  std::string file;
  GeoFrame geo;
  OGRSpatialReference wgs84, dem_srs;
  std::unique_ptr<OGRCoordinateTransformation> to_dem;
  std::mutex mutex;  // OGRCoordinateTransformation objects are not thread-safe (GDAL docs)
  double inv_gt[6] = {0, 0, 0, 0, 0, 0};
  int raster_w = 0, raster_h = 0;
  int win_x0 = 0, win_y0 = 0, win_w = 0, win_h = 0;
  std::vector<double> cells;  // win_w x win_h, row-major; NaN = no data
  double origin_abs = 0.0;
  double min_z = 0.0, max_z = 0.0, step_m = 0.5;
  TerrainInfo info;

  explicit Impl(const GeoFrame& g) : geo(g) {}

  // Pixel coordinates (GDAL's: pixel (i, j) covers [i, i+1) x [j, j+1)) of a W point.
  std::optional<Eigen::Vector2d> pixelOf(double x, double y) {
    const Geodetic g = geo.toGeodetic(Vec3(x, y, 0.0));
    double X = g.lon_deg, Y = g.lat_deg;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!to_dem->Transform(1, &X, &Y)) return std::nullopt;
    }
    return Eigen::Vector2d(inv_gt[0] + X * inv_gt[1] + Y * inv_gt[2], inv_gt[3] + X * inv_gt[4] + Y * inv_gt[5]);
  }

  std::optional<double> sample(double x, double y) {
    const auto px = pixelOf(x, y);
    if (!px || !px->allFinite()) return std::nullopt;
    if (px->x() < 0.0 || px->y() < 0.0 || px->x() > raster_w || px->y() > raster_h) return std::nullopt;
    // Bilinear between pixel centres; the outer half pixel takes the edge row or column.
    const double u = std::clamp(px->x() - 0.5 - win_x0, 0.0, static_cast<double>(win_w - 1));
    const double v = std::clamp(px->y() - 0.5 - win_y0, 0.0, static_cast<double>(win_h - 1));
    if (px->x() < win_x0 || px->y() < win_y0 || px->x() > win_x0 + win_w || px->y() > win_y0 + win_h) return std::nullopt;
    const int i0 = std::min(static_cast<int>(std::floor(u)), std::max(0, win_w - 2));
    const int j0 = std::min(static_cast<int>(std::floor(v)), std::max(0, win_h - 2));
    const int i1 = std::min(i0 + 1, win_w - 1), j1 = std::min(j0 + 1, win_h - 1);
    const double a = u - i0, b = v - j0;
    auto at = [&](int i, int j) { return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(win_w) + static_cast<std::size_t>(i)]; };
    const double z00 = at(i0, j0), z10 = at(i1, j0), z01 = at(i0, j1), z11 = at(i1, j1);
    if (std::isnan(z00) || std::isnan(z10) || std::isnan(z01) || std::isnan(z11)) return std::nullopt;
    return (1 - a) * (1 - b) * z00 + a * (1 - b) * z10 + (1 - a) * b * z01 + a * b * z11;
  }
};

namespace {

// GDAL reports through CPLError; collect the last message instead of printing it.
struct QuietGdal {
  QuietGdal() { CPLPushErrorHandler(CPLQuietErrorHandler); CPLErrorReset(); }
  ~QuietGdal() { CPLPopErrorHandler(); }
  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? std::string(": ") + m : std::string();
  }
};

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};

std::string latLon(const GeoFrame& geo, double x, double y) {
  const Geodetic g = geo.toGeodetic(Vec3(x, y, 0.0));
  char buf[96];
  std::snprintf(buf, sizeof buf, "lat %.6f, lon %.6f (E %.1f, N %.1f m)", g.lat_deg, g.lon_deg, x, y);
  return buf;
}

}  // namespace

DemTerrain::DemTerrain(const std::filesystem::path& file, const GeoFrame& geo, const Eigen::AlignedBox2d& region_W)
    : impl_(std::make_unique<Impl>(geo)) {
  Impl& m = *impl_;
  m.file = file.string();
  const InputError::Where where{m.file, 0, ""};
  auto fail = [&](const std::string& why) { throw InputError("DEM " + why, where); };
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  const QuietGdal quiet;
  std::unique_ptr<GDALDataset, DatasetCloser> ds(GDALDataset::Open(m.file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) fail("cannot be read by GDAL" + QuietGdal::last());
  if (ds->GetRasterCount() < 1) fail("has no raster band");
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None) fail("has no georeference (geotransform)");
  if (!GDALInvGeoTransform(gt, m.inv_gt)) fail("has a degenerate geotransform");
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  if (!srs || srs->IsEmpty()) fail("has no coordinate reference system");
  m.dem_srs = *srs;
  m.dem_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  m.wgs84.SetWellKnownGeogCS("WGS84");
  m.wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // x = lon, y = lat
  m.to_dem.reset(OGRCreateCoordinateTransformation(&m.wgs84, &m.dem_srs));
  if (!m.to_dem) fail("CRS cannot be reached from WGS84" + QuietGdal::last());
  m.raster_w = ds->GetRasterXSize();
  m.raster_h = ds->GetRasterYSize();
  if (m.raster_w < 1 || m.raster_h < 1) fail("is empty");

  // The window of the raster over region_W: its outline's points in pixel coordinates.
  double c0 = 1e300, r0 = 1e300, c1 = -1e300, r1 = -1e300;
  constexpr int kN = 16;
  for (int i = 0; i <= kN; ++i)
    for (int j = 0; j <= kN; ++j) {
      if (i != 0 && i != kN && j != 0 && j != kN) continue;
      const Eigen::Vector2d q = region_W.min() + (region_W.max() - region_W.min()).cwiseProduct(Eigen::Vector2d(i, j) / kN);
      const auto px = m.pixelOf(q.x(), q.y());
      if (!px || !px->allFinite()) fail("point " + latLon(geo, q.x(), q.y()) + " cannot be transformed to its CRS");
      c0 = std::min(c0, px->x()), c1 = std::max(c1, px->x());
      r0 = std::min(r0, px->y()), r1 = std::max(r1, px->y());
    }
  m.win_x0 = std::clamp(static_cast<int>(std::floor(c0)) - 2, 0, m.raster_w);
  m.win_y0 = std::clamp(static_cast<int>(std::floor(r0)) - 2, 0, m.raster_h);
  const int x1 = std::clamp(static_cast<int>(std::ceil(c1)) + 2, 0, m.raster_w);
  const int y1 = std::clamp(static_cast<int>(std::ceil(r1)) + 2, 0, m.raster_h);
  m.win_w = x1 - m.win_x0;
  m.win_h = y1 - m.win_y0;
  if (m.win_w < 1 || m.win_h < 1) fail("does not cover the flight (the area around " + latLon(geo, 0.0, 0.0) + ")");
  if (static_cast<double>(m.win_w) * m.win_h > 2.0e8) fail("window over the flight is too large to read (more than 2e8 cells)");
  m.cells.resize(static_cast<std::size_t>(m.win_w) * static_cast<std::size_t>(m.win_h));
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (band->RasterIO(GF_Read, m.win_x0, m.win_y0, m.win_w, m.win_h, m.cells.data(), m.win_w, m.win_h, GDT_Float64, 0, 0) != CE_None)
    fail("band 1 cannot be read" + QuietGdal::last());
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  for (double& z : m.cells)
    if ((has_nodata && z == nodata) || !std::isfinite(z)) z = std::numeric_limits<double>::quiet_NaN();

  const auto origin = m.sample(0.0, 0.0);
  if (!origin) fail("has no data under W's origin, the take-off point (" + latLon(geo, 0.0, 0.0) + ")");
  m.origin_abs = *origin;
  double lo = 1e300, hi = -1e300;
  for (double z : m.cells)
    if (!std::isnan(z)) lo = std::min(lo, z), hi = std::max(hi, z);
  m.min_z = lo - m.origin_abs;
  m.max_z = hi - m.origin_abs;

  // Step of the ray search: half a pixel in metres.
  double unit_m = 1.0;
  if (m.dem_srs.IsGeographic()) unit_m = 111320.0 * std::cos(geo.originLat() * M_PI / 180.0);
  else unit_m = m.dem_srs.GetLinearUnits();
  const double pixel = std::min(std::hypot(gt[1], gt[4]), std::hypot(gt[2], gt[5])) * unit_m;
  m.step_m = std::clamp(0.5 * pixel, 0.05, 5.0);

  m.info.model = "dem";
  m.info.file = m.file;
  const char* name = m.dem_srs.GetName();
  m.info.crs = name ? name : "";
  if (const char* code = m.dem_srs.GetAuthorityCode(nullptr); code && m.dem_srs.GetAuthorityName(nullptr))
    m.info.crs += std::string(" (") + m.dem_srs.GetAuthorityName(nullptr) + ":" + code + ")";
  m.info.width_px = m.raster_w;
  m.info.height_px = m.raster_h;
  m.info.pixel_size_x = std::hypot(gt[1], gt[4]);
  m.info.pixel_size_y = std::hypot(gt[2], gt[5]);
  m.info.origin_height_m = m.origin_abs;
  m.info.min_z_m = m.min_z;
  m.info.max_z_m = m.max_z;
}

DemTerrain::~DemTerrain() = default;

std::optional<double> DemTerrain::heightAt(double x, double y) const {
  const auto z = impl_->sample(x, y);
  if (!z) return std::nullopt;
  return *z - impl_->origin_abs;
}

std::optional<double> DemTerrain::absoluteHeightAt(double x, double y) const { return impl_->sample(x, y); }
double DemTerrain::minHeight() const { return impl_->min_z; }
double DemTerrain::maxHeight() const { return impl_->max_z; }
double DemTerrain::stepHint() const { return impl_->step_m; }
TerrainInfo DemTerrain::info() const { return impl_->info; }

void requireTerrainCovers(const Terrain& t, const std::string& file, const Vec3& p_W, const std::string& what) {
  if (t.heightAt(p_W.x(), p_W.y())) return;
  char buf[96];
  std::snprintf(buf, sizeof buf, " (E %.1f, N %.1f m)", p_W.x(), p_W.y());
  throw InputError("the DEM does not cover the flight: no data under " + what + buf, InputError::Where{file, 0, ""});
}

std::optional<double> lowestGroundUnder(const Terrain& t, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int samples) {
  std::optional<double> low;
  const int n = std::max(2, samples);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = lo.x() + (hi.x() - lo.x()) * i / (n - 1), y = lo.y() + (hi.y() - lo.y()) * j / (n - 1);
      if (const auto z = t.heightAt(x, y)) low = low ? std::min(*low, *z) : *z;
    }
  return low;
}

}  // namespace gapf::mapping

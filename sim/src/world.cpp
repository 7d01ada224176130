#include "monoquad/sim/world.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "monoquad/sim/texture.h"

namespace monoquad {
namespace sim {

namespace {

// A brightness change: from `start` the gain ramps from 1 to `gain` over `ramp` seconds, and
// after `end` back to 1 over the same time (a step when ramp = 0).
struct LightingEvent {
  double start = 0;
  double end = std::numeric_limits<double>::infinity();
  double gain = 1;
  double ramp = 0;

  double at(double t) const {
    auto rise = [this](double dt) {
      if (dt < 0) return 0.0;
      return ramp > 0 ? std::min(1.0, dt / ramp) : 1.0;
    };
    const double w = rise(t - start) - (std::isfinite(end) ? rise(t - end) : 0.0);
    return 1.0 + (gain - 1.0) * w;
  }
};

struct QualitySettings {
  double cell = 0.1;         // [m] grid pitch
  double scale = 0.01;       // [m] texel size at which gradients are taken
  double min_energy = 2.0;   // [DN^2/texel^2] quality 0 at and below (~5x camera noise)
  double full_energy = 25.0;  // [DN^2/texel^2] quality 1 at and above
};

}  // namespace

struct World::Impl {
  cv::Mat texture;
  double mpp = 0.005;
  Eigen::Vector2d top_left = Eigen::Vector2d::Zero();
  std::vector<LightingEvent> lighting;
  std::vector<FloorBox> boxes;
  QualitySettings quality;
  cv::Mat quality_grid;  // CV_32F, cell (i, j) centred at top_left + ((j + 0.5), -(i + 0.5)) cell
};

namespace {

// Field access with messages naming the file and the field ("texture/metres_per_pixel").
class Fields {
 public:
  explicit Fields(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw WorldError(origin_ + ": field '" + field + "': " + what);
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || n.IsNull()) fail(field, "missing");
    if (!n.IsScalar()) fail(field, "must be a number");
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }
  double number(const YAML::Node& parent, const std::string& key, const std::string& field,
                double fallback) const {
    const YAML::Node n = parent[key];
    return n.IsDefined() ? number(n, field) : fallback;
  }
  double positive(const YAML::Node& parent, const std::string& key, const std::string& field,
                  double fallback) const {
    const double v = number(parent, key, field, fallback);
    if (!(v > 0)) fail(field, "must be positive, got " + std::to_string(v));
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || n.IsNull()) fail(field, "missing");
    if (!n.IsScalar()) fail(field, "must be a string");
    return n.Scalar();
  }
  Eigen::Vector2d pair(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined()) fail(field, "missing");
    if (!n.IsSequence() || n.size() != 2) fail(field, "must be a list of two numbers [x, y]");
    return {number(n[0], field + "[0]"), number(n[1], field + "[1]")};
  }
  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

const YAML::Node child(const YAML::Node& parent, const std::string& key) {
  const YAML::Node& p = parent;  // const lookup never inserts the key
  return p[key];
}

cv::Mat loadTexture(const YAML::Node& tex, const Fields& f, const std::string& base_dir,
                    double mpp, Eigen::Vector2d& size_m) {
  const YAML::Node image = child(tex, "image"), generate = child(tex, "generate");
  if (image.IsDefined() == generate.IsDefined()) {
    f.fail("texture", "needs exactly one of 'image' (a file) and 'generate'");
  }
  constexpr double kMaxTexels = 150e6;  // ~200 MB with the pyramid
  cv::Mat out;
  if (image.IsDefined()) {
    if (child(tex, "size").IsDefined()) f.fail("texture/size", "is given by the image (use 'tile' to repeat it)");
    std::string path = f.text(image, "texture/image");
    if (!path.empty() && path[0] != '/') path = base_dir + "/" + path;
    cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) f.fail("texture/image", "cannot read image '" + path + "'");
    int nx = 1, ny = 1;
    if (child(tex, "tile").IsDefined()) {
      const Eigen::Vector2d tile = f.pair(child(tex, "tile"), "texture/tile");
      if (tile.x() < 1 || tile.y() < 1 || tile.x() != std::floor(tile.x()) || tile.y() != std::floor(tile.y())) {
        f.fail("texture/tile", "must be two whole numbers >= 1");
      }
      nx = static_cast<int>(tile.x());
      ny = static_cast<int>(tile.y());
    }
    if (static_cast<double>(img.cols) * nx * img.rows * ny > kMaxTexels) f.fail("texture/tile", "texture too large");
    // Mirrored tiles join without seams.
    cv::Mat flipped_x, flipped_y, flipped_xy;
    cv::flip(img, flipped_x, 1);
    cv::flip(img, flipped_y, 0);
    cv::flip(img, flipped_xy, -1);
    out.create(img.rows * ny, img.cols * nx, CV_8U);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const cv::Mat& src = (i % 2) ? ((j % 2) ? flipped_xy : flipped_x) : ((j % 2) ? flipped_y : img);
        src.copyTo(out(cv::Rect(i * img.cols, j * img.rows, img.cols, img.rows)));
      }
    }
  } else {
    TextureSpec spec;
    if (!generate.IsMap()) f.fail("texture/generate", "must be a map {kind: ..., seed: ...}");
    if (child(generate, "kind").IsDefined()) spec.kind = f.text(child(generate, "kind"), "texture/generate/kind");
    const auto& kinds = TextureSpec::kinds();
    if (std::find(kinds.begin(), kinds.end(), spec.kind) == kinds.end()) {
      f.fail("texture/generate/kind", "unknown kind '" + spec.kind + "' (rich, checker, markers)");
    }
    const double seed = f.number(generate, "seed", "texture/generate/seed", 1);
    if (seed < 0 || seed != std::floor(seed)) f.fail("texture/generate/seed", "must be a whole number >= 0");
    spec.seed = static_cast<std::uint64_t>(seed);
    spec.feature_size = f.positive(generate, "feature_size", "texture/generate/feature_size", spec.feature_size);
    spec.marker_sigma = f.positive(generate, "marker_sigma", "texture/generate/marker_sigma", spec.marker_sigma);
    spec.contrast = f.number(generate, "contrast", "texture/generate/contrast", spec.contrast);
    if (spec.contrast < 0 || spec.contrast > 1) f.fail("texture/generate/contrast", "must be in [0, 1]");
    const Eigen::Vector2d size = f.pair(child(tex, "size"), "texture/size");
    if (!(size.x() > 0 && size.y() > 0)) f.fail("texture/size", "must be positive");
    spec.metres_per_pixel = mpp;
    const double w = std::round(size.x() / mpp), h = std::round(size.y() / mpp);
    if (w * h > kMaxTexels) {
      f.fail("texture/size", "texture too large (" + std::to_string(w * h / 1e6) + " Mpx; raise metres_per_pixel)");
    }
    spec.width = std::max(1, static_cast<int>(w));
    spec.height = std::max(1, static_cast<int>(h));
    out = generateTexture(spec);
  }
  size_m = {out.cols * mpp, out.rows * mpp};
  return out;
}

// Regions are painted in order: uniform grey, low contrast (deviations from the mean scaled)
// or the base texture again (a textured carpet on a painted floor).
void paintRegions(const YAML::Node& regions, const Fields& f, World::Impl& w) {
  if (!regions.IsDefined() || regions.IsNull()) return;
  if (!regions.IsSequence()) f.fail("regions", "must be a list");
  const cv::Mat base = w.texture.clone();
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const YAML::Node r = regions[i];
    const std::string name = "regions[" + std::to_string(i) + "]";
    if (!r.IsMap()) f.fail(name, "must be a map");
    std::vector<Eigen::Vector2d> corners;
    const YAML::Node rect = child(r, "rectangle"), poly = child(r, "polygon");
    if (rect.IsDefined() == poly.IsDefined()) f.fail(name, "needs exactly one of 'rectangle' and 'polygon'");
    if (rect.IsDefined()) {
      const Eigen::Vector2d lo = f.pair(child(rect, "min"), name + "/rectangle/min");
      const Eigen::Vector2d hi = f.pair(child(rect, "max"), name + "/rectangle/max");
      if (!(hi.x() > lo.x() && hi.y() > lo.y())) f.fail(name + "/rectangle", "max must exceed min");
      corners = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
    } else {
      if (!poly.IsSequence() || poly.size() < 3) f.fail(name + "/polygon", "must be a list of at least 3 [x, y] points");
      for (std::size_t k = 0; k < poly.size(); ++k) {
        corners.push_back(f.pair(poly[k], name + "/polygon[" + std::to_string(k) + "]"));
      }
    }
    // Sub-texel polygon edges (fillPoly with 4 fractional bits).
    constexpr int kShift = 4;
    std::vector<cv::Point> pts;
    for (const Eigen::Vector2d& c : corners) {
      const double u = (c.x() - w.top_left.x()) / w.mpp - 0.5, v = (w.top_left.y() - c.y()) / w.mpp - 0.5;
      pts.emplace_back(static_cast<int>(std::lround(u * (1 << kShift))), static_cast<int>(std::lround(v * (1 << kShift))));
    }
    cv::Mat mask = cv::Mat::zeros(w.texture.size(), CV_8U);
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_8, kShift);
    const std::string paint = f.text(child(r, "paint"), name + "/paint");
    if (paint == "uniform") {
      const double grey = f.number(child(r, "grey"), name + "/grey");
      if (grey < 0 || grey > 255) f.fail(name + "/grey", "must be in [0, 255]");
      w.texture.setTo(cv::Scalar(grey), mask);
    } else if (paint == "low_contrast") {
      const double contrast = f.number(child(r, "contrast"), name + "/contrast");
      if (contrast < 0 || contrast > 1) f.fail(name + "/contrast", "must be in [0, 1]");
      double mean = cv::mean(base, mask)[0];
      if (child(r, "grey").IsDefined()) mean = f.number(child(r, "grey"), name + "/grey");
      cv::Mat scaled;
      base.convertTo(scaled, CV_8U, contrast, mean * (1.0 - contrast));
      scaled.copyTo(w.texture, mask);
    } else if (paint == "texture") {
      base.copyTo(w.texture, mask);
    } else {
      f.fail(name + "/paint", "'" + paint + "' is not one of uniform, low_contrast, texture");
    }
  }
}

void readLighting(const YAML::Node& lighting, const Fields& f, World::Impl& w) {
  if (!lighting.IsDefined() || lighting.IsNull()) return;
  if (!lighting.IsSequence()) f.fail("lighting", "must be a list of events");
  for (std::size_t i = 0; i < lighting.size(); ++i) {
    const YAML::Node e = lighting[i];
    const std::string name = "lighting[" + std::to_string(i) + "]";
    if (!e.IsMap()) f.fail(name, "must be a map {start, end, gain, ramp}");
    LightingEvent ev;
    ev.start = f.number(child(e, "start"), name + "/start");
    ev.end = f.number(e, "end", name + "/end", ev.end);
    ev.gain = f.number(child(e, "gain"), name + "/gain");
    ev.ramp = f.number(e, "ramp", name + "/ramp", 0.0);
    if (!(ev.gain > 0)) f.fail(name + "/gain", "must be positive");
    if (ev.ramp < 0) f.fail(name + "/ramp", "must be >= 0");
    if (!(ev.end >= ev.start)) f.fail(name + "/end", "must not be before start");
    w.lighting.push_back(ev);
  }
}

void readBoxes(const YAML::Node& boxes, const Fields& f, World::Impl& w) {
  if (!boxes.IsDefined() || boxes.IsNull()) return;
  if (!boxes.IsSequence()) f.fail("boxes", "must be a list of boxes");
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const YAML::Node n = boxes[i];
    const std::string name = "boxes[" + std::to_string(i) + "]";
    if (!n.IsMap()) f.fail(name, "must be a map {centre, size, height, texture_offset or grey}");
    FloorBox b;
    b.centre = f.pair(child(n, "centre"), name + "/centre");
    b.size = f.pair(child(n, "size"), name + "/size");
    if (!(b.size.x() > 0 && b.size.y() > 0)) f.fail(name + "/size", "must be positive");
    if (!child(n, "height").IsDefined()) f.fail(name + "/height", "missing");
    b.height = f.positive(n, "height", name + "/height", 0.0);
    if (child(n, "texture_offset").IsDefined()) {
      b.texture_offset = f.pair(child(n, "texture_offset"), name + "/texture_offset");
    }
    if (child(n, "grey").IsDefined()) {
      if (child(n, "texture_offset").IsDefined()) f.fail(name, "has both grey and texture_offset");
      b.grey = f.number(child(n, "grey"), name + "/grey");
      if (*b.grey < 0 || *b.grey > 255) f.fail(name + "/grey", "must be in [0, 255]");
    }
    w.boxes.push_back(b);
  }
}

// Quality grid: per cell the smaller eigenvalue of the mean gradient structure tensor
// (Shi-Tomasi: high only where gradients point in two directions, as a corner tracker needs),
// measured on the texture resampled to `scale`, mapped to [0, 1] by a smoothstep in log energy.
void computeQuality(World::Impl& w) {
  const QualitySettings& q = w.quality;
  cv::Mat img;
  const double factor = std::max(1.0, q.scale / w.mpp);
  cv::resize(w.texture, img, cv::Size(), 1.0 / factor, 1.0 / factor, cv::INTER_AREA);
  img.convertTo(img, CV_32F);
  cv::Mat gx, gy;
  cv::Sobel(img, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);  // DN per texel of the `scale` grid
  cv::Sobel(img, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  const int cols = std::max(1, static_cast<int>(std::round(w.texture.cols * w.mpp / q.cell)));
  const int rows = std::max(1, static_cast<int>(std::round(w.texture.rows * w.mpp / q.cell)));
  cv::Mat xx, xy, yy;
  cv::resize(gx.mul(gx), xx, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
  cv::resize(gx.mul(gy), xy, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
  cv::resize(gy.mul(gy), yy, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
  w.quality_grid.create(rows, cols, CV_32F);
  const double lo = std::log(q.min_energy), hi = std::log(q.full_energy);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double a = xx.at<float>(i, j), b = xy.at<float>(i, j), c = yy.at<float>(i, j);
      const double lambda_min = 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + b * b);
      double s = lambda_min > 0 ? (std::log(lambda_min) - lo) / (hi - lo) : 0.0;
      s = std::clamp(s, 0.0, 1.0);
      w.quality_grid.at<float>(i, j) = static_cast<float>(s * s * (3 - 2 * s));
    }
  }
}

void readQuality(const YAML::Node& n, const Fields& f, QualitySettings& q) {
  if (!n.IsDefined() || n.IsNull()) return;
  if (!n.IsMap()) f.fail("feature_quality", "must be a map");
  q.cell = f.positive(n, "cell", "feature_quality/cell", q.cell);
  q.scale = f.positive(n, "scale", "feature_quality/scale", q.scale);
  q.min_energy = f.positive(n, "min_energy", "feature_quality/min_energy", q.min_energy);
  q.full_energy = f.positive(n, "full_energy", "feature_quality/full_energy", q.full_energy);
  if (!(q.full_energy > q.min_energy)) f.fail("feature_quality/full_energy", "must exceed min_energy");
}

std::shared_ptr<const World> build(const YAML::Node& root, const Fields& f, const std::string& base_dir) {
  if (!root.IsMap()) throw WorldError(f.origin() + ": a world file must be a YAML map");
  auto impl = std::make_unique<World::Impl>();
  const YAML::Node tex = child(root, "texture");
  if (!tex.IsDefined()) f.fail("texture", "missing");
  if (!tex.IsMap()) f.fail("texture", "must be a map");
  if (!child(tex, "metres_per_pixel").IsDefined()) f.fail("texture/metres_per_pixel", "missing");
  impl->mpp = f.positive(tex, "metres_per_pixel", "texture/metres_per_pixel", 0.0);
  Eigen::Vector2d size_m;
  try {
    impl->texture = loadTexture(tex, f, base_dir, impl->mpp, size_m);
  } catch (const std::invalid_argument& e) {
    f.fail("texture/generate", e.what());
  }
  const Eigen::Vector2d centre =
      child(tex, "centre").IsDefined() ? f.pair(child(tex, "centre"), "texture/centre") : Eigen::Vector2d::Zero();
  impl->top_left = {centre.x() - 0.5 * size_m.x(), centre.y() + 0.5 * size_m.y()};
  paintRegions(child(root, "regions"), f, *impl);
  readLighting(child(root, "lighting"), f, *impl);
  readBoxes(child(root, "boxes"), f, *impl);
  readQuality(child(root, "feature_quality"), f, impl->quality);
  computeQuality(*impl);
  return std::make_shared<const World>(std::move(impl));
}

}  // namespace

std::shared_ptr<const World> World::load(const std::string& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) throw WorldError(yaml_path + ": cannot read world file");
  std::stringstream text;
  text << in.rdbuf();
  const std::size_t slash = yaml_path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : yaml_path.substr(0, slash);
  return parse(text.str(), dir, yaml_path);
}

std::shared_ptr<const World> World::parse(const std::string& yaml_text, const std::string& base_dir,
                                          const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw WorldError(origin + ": malformed YAML: " + e.what());
  }
  return build(root, Fields(origin), base_dir);
}

std::shared_ptr<const World> World::fromTexture(const cv::Mat& texture, double metres_per_pixel,
                                                const Eigen::Vector2d& top_left) {
  if (texture.empty() || texture.type() != CV_8UC1) throw WorldError("fromTexture: texture must be CV_8UC1");
  if (!(metres_per_pixel > 0)) throw WorldError("fromTexture: metres_per_pixel must be positive");
  auto impl = std::make_unique<Impl>();
  impl->texture = texture.clone();
  impl->mpp = metres_per_pixel;
  impl->top_left = top_left;
  computeQuality(*impl);
  return std::make_shared<const World>(std::move(impl));
}

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;

const cv::Mat& World::texture() const { return impl_->texture; }
double World::metresPerPixel() const { return impl_->mpp; }
Eigen::Vector2d World::topLeft() const { return impl_->top_left; }

Eigen::Vector2d World::toTexture(double x, double y) const {
  return {(x - impl_->top_left.x()) / impl_->mpp - 0.5, (impl_->top_left.y() - y) / impl_->mpp - 0.5};
}

bool World::contains(double x, double y) const {
  const double dx = x - impl_->top_left.x(), dy = impl_->top_left.y() - y;
  return dx >= 0 && dy >= 0 && dx <= impl_->texture.cols * impl_->mpp && dy <= impl_->texture.rows * impl_->mpp;
}

double World::featureQuality(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !contains(x, y)) return 0.0;
  const cv::Mat& g = impl_->quality_grid;
  // Bilinear between cell centres.
  const double cell_x = impl_->texture.cols * impl_->mpp / g.cols;
  const double cell_y = impl_->texture.rows * impl_->mpp / g.rows;
  const double fu = std::clamp((x - impl_->top_left.x()) / cell_x - 0.5, 0.0, g.cols - 1.0);
  const double fv = std::clamp((impl_->top_left.y() - y) / cell_y - 0.5, 0.0, g.rows - 1.0);
  const int j = static_cast<int>(fu), i = static_cast<int>(fv);
  const double a = fu - j, b = fv - i;
  auto at = [&g](int r, int c) {
    return static_cast<double>(g.at<float>(std::min(r, g.rows - 1), std::min(c, g.cols - 1)));
  };
  return (1 - b) * ((1 - a) * at(i, j) + a * at(i, j + 1)) + b * ((1 - a) * at(i + 1, j) + a * at(i + 1, j + 1));
}

const std::vector<FloorBox>& World::boxes() const { return impl_->boxes; }

double World::lightingGain(double t) const {
  double g = 1.0;
  for (const LightingEvent& e : impl_->lighting) g *= e.at(t);
  return g;
}

}  // namespace sim
}  // namespace monoquad

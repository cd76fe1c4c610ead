#pragma once
// Internals of the scene generator: a deterministic random stream, a small raster canvas for the
// procedural textures (which remembers the boundaries it paints, in UV), and the SceneBuilder that
// turns boxes, cylinders and painted decals into meshes plus candidate feature edges.
//
// World frame (glTF): x right, y up, z towards the viewer. Layout code speaks in (x, y, f) with
// f = -z the distance ahead of the rig, through at(x, y, f).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/sim/scene_generator.hpp"

namespace mfcalib::sim::gen {

/// splitmix64-based stream; identical on every platform (no std:: distributions).
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream);
  std::uint64_t next();
  double uniform();                          ///< [0, 1)
  double uniform(double lo, double hi);      ///< [lo, hi)
  int integer(int lo, int hi);               ///< [lo, hi] inclusive
  bool chance(double p) { return uniform() < p; }
 private:
  std::uint64_t state_;
};
/// Stable 64-bit hash of a string (FNV-1a), to derive per-kind streams.
std::uint64_t hashString(const std::string& s);

using Rgb = Eigen::Vector3d;  ///< sRGB-encoded colour, 0-1 per channel

/// Population variation (SceneGeneratorOptions::vary). It draws from its own stream, so a kind's
/// base draws are the same with and without it; off, every call returns its base value.
class Vary {
 public:
  Vary(bool on, std::uint64_t seed, std::uint64_t stream) : on_(on), rng_(seed, stream ^ 0x5DEECE66Dull) {}
  bool on() const { return on_; }
  double pick(double base, double lo, double hi) { return on_ ? rng_.uniform(lo, hi) : base; }  ///< uniform
  /// Log-uniform in [lo, hi]: reflectivities and sizes spread over ratios, not differences.
  double logPick(double base, double lo, double hi);
  int count(int base, int lo, int hi) { return on_ ? rng_.integer(lo, hi) : base; }
  /// Colour: each channel x a factor in [1 - amount, 1 + amount], clamped to [0, 1].
  Rgb tint(const Rgb& base, double amount);
  Rng& rng() { return rng_; }

 private:
  bool on_;
  Rng rng_;
};

inline Eigen::Vector3d at(double x, double y, double f) { return {x, y, -f}; }

/// sRGB-encoded luma of an sRGB colour, from the linear Rec. 709 luminance (what a camera shows).
double srgbLuma(const Rgb& c);
double srgbToLinear(double v);
double linearToSrgb(double v);

/// A painted boundary in texture space: u right, v down, both in [0,1] over one texture tile.
struct UvSegment {
  Eigen::Vector2d a, b;
  double contrast = 0.0;  ///< measured on the finished image (so overpainted boundaries fade)
};

/// A texture under construction: an sRGB float raster with anti-aliased shapes.
class Canvas {
 public:
  Canvas(int width, int height, const Rgb& background);
  int width() const { return w_; }
  int height() const { return h_; }
  /// Shapes take texture coordinates in [0,1]; `edges` records their outline as UvSegments.
  void rect(double u0, double v0, double u1, double v1, const Rgb& c, bool edges = true);
  void circle(double u, double v, double r_u, const Rgb& c, bool edges = true);  ///< r in units of width
  void polygon(const std::vector<Eigen::Vector2d>& uv, const Rgb& c, bool edges = true);
  /// Multiplies every texel by (1 + amplitude * n) with smooth value noise n in [-1,1] at `cells` cells.
  void noise(Rng& rng, double amplitude, int cells, bool tileable = true);
  /// Finishes: 8-bit image, contrast of each recorded boundary measured across it, low ones dropped.
  GenTexture finish(const std::string& name, bool repeat, std::vector<UvSegment>* edges,
                    double min_contrast = 0.02) const;
  Rgb pixel(int x, int y) const;

 private:
  void cover(double u0, double v0, double u1, double v1, const Rgb& c,
             const std::function<bool(double, double)>& inside);
  int w_, h_;
  std::vector<Rgb> px_;
  std::vector<UvSegment> segs_;
};

/// A texture with the boundaries painted on it.
struct TextureArt {
  GenTexture texture;
  std::vector<UvSegment> edges;
};

// Procedural textures (textures.cpp). `n` is the texel size along the main side.
TextureArt posterTexture(Rng& rng, int n);               ///< shapes, title bar, text-like blocks
TextureArt checkerTexture(int n, int cols, int rows, const Rgb& a, const Rgb& b);  ///< with a white margin
TextureArt brickTexture(Rng& rng, int n);                ///< one tile = 4 courses x 2 bricks
TextureArt floorTileTexture(Rng& rng, int n, const Rgb& tile, const Rgb& grout);  ///< one tile + grout
TextureArt plasterTexture(Rng& rng, int n);              ///< near-white, faint noise (tint by material)
TextureArt asphaltTexture(Rng& rng, int n);
TextureArt grassTexture(Rng& rng, int n);
TextureArt foliageTexture(Rng& rng, int n);
TextureArt hazardTapeTexture(int n);                     ///< yellow/black diagonal stripes
TextureArt doorTexture(Rng& rng, int n, const Rgb& leaf);  ///< frame, leaf, handle, vision panel
TextureArt windowTexture(Rng& rng, int n);               ///< frame, mullions, dark glass
TextureArt signTexture(int n, int design);              ///< 0 speed limit, 1 warning, 2 info, 3 stop-like
TextureArt whiteboardTexture(Rng& rng, int n);
TextureArt toneTexture(Rng& rng, int n, double grey, double delta);  ///< grey shapes `delta` off a grey ground

/// addMaterial's reflectivity for a material whose LiDAR reflectivity is its texture's luminance
/// (times the base colour's): no extras.lidar_reflectivity is written (the loader's rule, scene.hpp).
constexpr double kFromTexture = -1.0;

/// Builds meshes, materials and candidate edges into a GeneratedScene.
class SceneBuilder {
 public:
  explicit SceneBuilder(GeneratedScene* out)
      : s_(out), vary_(out->options.vary, out->options.seed, hashString(out->options.kind)) {}

  /// The population variation of this scene (off unless SceneGeneratorOptions::vary).
  Vary& vary() { return vary_; }

  int addTexture(TextureArt art);  ///< returns the texture index; art.edges kept for decals/tiles
  const std::vector<UvSegment>& textureEdges(int texture) const { return tex_edges_[static_cast<size_t>(texture)]; }
  /// Material with a mean LiDAR reflectivity (extras.lidar_reflectivity; a texture modulates around
  /// it, scene/material.cpp), or kFromTexture. With variation on, the colour gets a tint of up to 10 %.
  int addMaterial(const std::string& name, const Rgb& color, int texture, double reflectivity,
                  bool retro = false);

  /// Box with centre c (x, y, z world), half sizes h, rotated by `yaw` (radians) about world y.
  /// UVs in metres / tile_m on every face (tile_m <= 0: 0..1 per face). Adds its 12 edges.
  int box(const std::string& name, const Eigen::Vector3d& c, const Eigen::Vector3d& h, int material,
          double yaw = 0.0, double tile_m = 0.0);
  /// Box given by min/max corners (axis aligned).
  int boxMinMax(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int material,
                double tile_m = 0.0) {
    return box(name, 0.5 * (lo + hi), 0.5 * (hi - lo).cwiseAbs(), material, 0.0, tile_m);
  }
  /// Room: the inside of an axis-aligned box (normals inwards); one mesh per face so floor, walls
  /// and ceiling can differ. Materials: floor, walls, ceiling. Adds the 12 corner edges.
  void room(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int floor,
            int walls, int ceiling, double tile_m);
  /// Cylinder from a to b, radius r, `segments` sides, both caps. Adds a contour edge.
  int cylinder(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
               int material, int segments = 16);
  /// Large textured ground/wall quad: corner o, spans U and V (UV (0,0) at o), tiled every tile_m.
  /// Texture boundaries of the tile are added when the texture has any.
  int quad(const std::string& name, const Eigen::Vector3d& o, const Eigen::Vector3d& U, const Eigen::Vector3d& V,
           int material, double tile_m = 0.0, bool texture_edges = false);
  /// A painted decal lying `lift` in front of a surface: top-left corner o, spans U (right) and V
  /// (down) in world units, whole texture once (or tiled every tile_m along U). Adds its outline
  /// (contrast against `surface_luma`) and, when `inner` is set, the texture's own boundaries.
  int decal(const std::string& name, const Eigen::Vector3d& o, const Eigen::Vector3d& U, const Eigen::Vector3d& V,
            int material, double surface_luma, bool inner = true, double lift = 0.004);

  /// decal() by centre point and unit axes (right, down as seen from the front), w x h metres.
  int decalAt(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& right,
              const Eigen::Vector3d& down, double w, double h, int material, double surface_luma, bool inner = true) {
    return decal(name, centre - 0.5 * w * right - 0.5 * h * down, w * right, h * down, material, surface_luma, inner);
  }
  /// A painted strip on the ground (y = `y`) from (x0, f0) to (x1, f1), `width` across.
  int groundLine(const std::string& name, double x0, double f0, double x1, double f1, double width, int material,
                 double ground_luma, double y = 0.0);
  /// Foliage: `cards` leaf cards (quads of about `card_m`, random orientation) scattered through the
  /// ellipsoid at `centre` with semi-axes `radii`. The gaps between cards let a beam through, so a
  /// LiDAR sees leaves and what lies behind in one footprint (mixed returns). No candidate edges:
  /// a crown has no edge a calibration can use.
  int foliage(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, int cards,
              double card_m, int material, Rng& rng);
  /// Luma the camera sees on a material (for decal contrast).
  double luma(int material) const { return s_->materials[static_cast<size_t>(material)].luminance; }

  GeneratedScene& scene() { return *s_; }

 private:
  int addMesh(GenMesh mesh);
  void addQuadTris(GenMesh* m, const std::array<Eigen::Vector3d, 4>& p, const std::array<Eigen::Vector2d, 4>& uv);
  void geometricEdge(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double width, int mesh);
  void textureEdge(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& n,
                   double contrast, int mesh);
  void mapTextureEdges(int mesh, int texture, const Eigen::Vector3d& o, const Eigen::Vector3d& U,
                       const Eigen::Vector3d& V, double reps_u, double reps_v, const Eigen::Vector3d& n,
                       double contrast_scale);

  GeneratedScene* s_;
  Vary vary_;
  std::vector<std::vector<UvSegment>> tex_edges_;
};

/// The sensor rig (SceneGeneratorOptions::rig): the LiDAR at `position` raised by the rig's height
/// offset, looking along world -z turned by `yaw_deg`, pitched by `pitch_deg` plus the rig's tilt
/// offset (negative = down); the camera at the rig's offset and mounting rotation. Defaults: the
/// paper's kind of rig, the camera 7.5 cm to the LiDAR's right, 3 cm below, 2 cm back, turned about
/// one degree.
void placeRig(GeneratedScene* s, const Eigen::Vector3d& position, double pitch_deg, double yaw_deg = 0.0);

// Scene kinds (indoor.cpp, outdoor.cpp, special.cpp).
void buildOffice(SceneBuilder& b, Rng& rng, double size, int n);
void buildCorridor(SceneBuilder& b, Rng& rng, double size, int n);
void buildLab(SceneBuilder& b, Rng& rng, double size, int n);
void buildFacade(SceneBuilder& b, Rng& rng, double size, int n);
void buildStreet(SceneBuilder& b, Rng& rng, double size, int n);
void buildOpen(SceneBuilder& b, Rng& rng, double size, int n);
void buildDegenerate(SceneBuilder& b, Rng& rng, double size, int n);
void buildBeam(SceneBuilder& b, Rng& rng, double size, int n);
void buildLot(SceneBuilder& b, Rng& rng, double size, int n);          // lot.cpp
void buildVegetation(SceneBuilder& b, Rng& rng, double size, int n);   // vegetation.cpp
void buildLowTexture(SceneBuilder& b, Rng& rng, double size, int n);   // plain.cpp
void buildLowContrast(SceneBuilder& b, Rng& rng, double size, int n);  // plain.cpp

}  // namespace mfcalib::sim::gen

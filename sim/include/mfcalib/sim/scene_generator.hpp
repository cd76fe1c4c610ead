#pragma once
// Procedural calibration scenes: `mfcalib scene KIND -o FILE.glb`.
//
// A generated scene is kept in memory with everything the generator knows about it — triangle
// meshes in the world frame, materials with their LiDAR reflectivity, textures painted in code,
// the sensor rig, and the list of candidate feature edges it created (box edges, pole contours,
// painted boundaries). encodeGlb() turns it into a glTF 2.0 binary that sim::Scene::load reads
// (conventions in scene.hpp and docs/scenes.md); analyzeEdges() classifies the candidate edges
// from the LiDAR's viewpoint into the paper's edge types (Sec. III-A: depth-continuous plane-plane
// edges, depth-discontinuous edges, and intensity/texture edges) and reports what the camera sees.
//
// Determinism: every random choice comes from a stream derived from (seed, kind, item index) with
// a fixed integer generator (no std:: distributions), and the glb bytes depend only on the options.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim {

struct SceneKindInfo {
  std::string name;         ///< "office", "corridor", ...
  std::string description;  ///< one line, for `mfcalib scene --list`
  std::string edge_mix;     ///< the edge mix the scene stresses (docs, --list)
  bool bundled = false;     ///< one of the scenes in scenes/ (seed 1): Table 1's set
  bool hopeless = false;    ///< no calibration can succeed (a calibrator must say "not converged")
  /// Camera exposure the kind is meant for, relative to the renderer's default (a dim scene < 1).
  double exposure_scale = 1.0;
  /// Free space around the kind's rig position (metres along the LiDAR's axes, before the rig's
  /// height offset): how far the camera may sit from the LiDAR and stay 0.3 m clear of the floor
  /// and 0.15 m clear of walls and ceiling (scene_population.hpp clips the baseline to it).
  double max_camera_lateral_m = 1.5;  ///< |y|
  double max_camera_up_m = 1.5, max_camera_down_m = 1.2;  ///< +z / -z
  double max_camera_back_m = 0.5, max_camera_forward_m = 0.5;  ///< -x / +x
};
/// All kinds, in a fixed order.
const std::vector<SceneKindInfo>& sceneKinds();
/// The kind of that name; throws mfcalib::Error listing the known kinds.
const SceneKindInfo& sceneKind(const std::string& name);

/// The sensor rig the kinds mount. The defaults are the paper's kind of rig (docs/scenes.md, "The
/// rig"): a Livox Avia with a 1280 x 1024 industrial camera bolted beside it.
struct GeneratorRig {
  double height_offset_m = 0.0;   ///< added to the kind's rig height
  double tilt_offset_deg = 0.0;   ///< added to the kind's pitch (positive = up)
  Eigen::Vector3d camera_in_lidar_m = Eigen::Vector3d(-0.02, -0.075, -0.03);  ///< camera centre, LiDAR frame
  /// Camera mounting rotation (rotation vector in camera axes, degrees) after the camera looks
  /// along the LiDAR's x axis with its image x along the LiDAR's -y.
  Eigen::Vector3d mount_rotation_deg = Eigen::Vector3d(0.8, -1.2, 0.5);
  int image_width = 1280, image_height = 1024;  ///< pixels
  /// Pinhole focal length, pixels: the glTF camera's yfov and the edge analysis's camera. A lens
  /// with distortion gets its own focal from the simulate options (scene_population.hpp).
  double camera_fx = 1100.0;
  void check() const;
};

struct SceneGeneratorOptions {
  std::string kind = "office";
  std::uint64_t seed = 1;
  double size = 1.0;         ///< layout scale (room/street extent), 0.8-1.25; content stays within the sensor ranges
  int texture_size = 256;    ///< texels along a poster/sign/tile texture (64-1024); PNG-compressed in the glb
  /// Population variation: also draw the materials (reflectivity, colour) and the layout values the
  /// kind keeps fixed otherwise (room height, road width, ...), from a second random stream, so the
  /// kind's own draws stay those of `seed`. Off for the bundled scenes.
  bool vary = false;
  GeneratorRig rig;
  void check() const;        ///< throws mfcalib::Error naming the bad option
};

/// An 8-bit sRGB RGB texture painted in code. Shared between materials by index.
struct GenTexture {
  std::string name;
  Image8 image;                 ///< channels = 3, top row first (glTF UV origin top left)
  bool repeat = true;           ///< REPEAT wrap (tiles) or CLAMP_TO_EDGE (posters, signs)
  double mean_luminance = 0.0;  ///< mean linear Rec. 709 luminance of the texels
};

struct GenMaterial {
  std::string name;
  Eigen::Vector3d base_color = Eigen::Vector3d::Ones();  ///< linear RGB factor
  int texture = -1;                                      ///< index into GeneratedScene::textures
  /// extras.lidar_reflectivity: the material's mean LiDAR reflectivity, the texture modulating
  /// around it (scene.hpp). < 0: not written, so the loader takes the base colour x texel luminance.
  double lidar_reflectivity = 0.5;
  bool retroreflective = false;
  bool reflectivity_from_texture = true;
  double luminance = 0.0;  ///< sRGB-encoded mean luminance the camera sees (for texture-edge contrast)
};

struct GenMesh {
  std::string name;  ///< object name (glTF node + mesh)
  int material = 0;
  std::vector<Eigen::Vector3f> positions;  ///< world frame, metres
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::uint32_t> indices;  ///< 3 per triangle
};

/// A candidate feature edge kept from generation. Geometric candidates are classified later from
/// the viewpoint (the same box edge is a crease from one side and a silhouette from another).
struct FeatureEdge {
  enum class Kind {
    kGeometric,  ///< a straight edge between two faces (box edges, room corners)
    kContour,    ///< the side of a cylinder (pole, leg, pipe): two contour lines from any viewpoint
    kTexture,    ///< a painted boundary on one surface (poster, tape, lane line)
  };
  Kind kind = Kind::kGeometric;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  ///< end points (cylinder axis)
  double radius = 0.0;         ///< kContour: cylinder radius, m
  double feature_width = 0.0;  ///< smallest adjacent face width (or diameter), m: bounds the probe offset
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< kTexture: outward normal of the painted surface
  double contrast = 0.0;       ///< kTexture: sRGB luminance difference across the boundary, 0-1
  int mesh = -1;               ///< index of the mesh that made it
};

struct GeneratedScene {
  SceneGeneratorOptions options;
  std::vector<GenTexture> textures;
  std::vector<GenMaterial> materials;
  std::vector<GenMesh> meshes;
  std::vector<FeatureEdge> edges;
  Isometry3d T_world_lidar = Isometry3d::Identity();     ///< LiDAR frame: x forward, y left, z up
  Isometry3d T_world_camera = Isometry3d::Identity();    ///< computer-vision frame: z forward, y down
  int image_width = 1280, image_height = 1024;           ///< the rig's camera (glTF perspective camera)
  double camera_fx = 1100.0;                             ///< pixels; square pixels, centred principal point
  Isometry3d T_camera_lidar() const { return T_world_camera.inverse() * T_world_lidar; }
  std::size_t triangleCount() const;
};

/// Builds the scene in memory. Throws mfcalib::Error for an unknown kind or bad options.
GeneratedScene generateScene(const SceneGeneratorOptions& options);

/// The glTF 2.0 binary (textures as embedded PNG buffer views). Byte-identical for equal options.
std::vector<std::uint8_t> encodeGlb(const GeneratedScene& scene);

struct SceneWriteResult {
  std::filesystem::path file;
  std::size_t bytes = 0, triangles = 0, meshes = 0, materials = 0, textures = 0, edges = 0;
};
/// encodeGlb + atomic write. Throws mfcalib::Error(file, ...) when it cannot write.
SceneWriteResult writeSceneGlb(const GeneratedScene& scene, const std::filesystem::path& file);

// ---------------------------------------------------------------------------------------------
// Edge mix from the scene geometry (not from a simulation). Every candidate edge is sampled; at each
// sample, rays from the LiDAR probe both sides of the edge (perpendicular to the edge and to the
// view ray): continuous depth with a normal change on both sides, over a plane-sized patch, makes a
// crease (depth-continuous); a depth jump or a miss on one side makes a silhouette (depth-
// discontinuous). Painted boundaries count as texture edges when their contrast is high enough.
// Only samples inside the LiDAR's field of view, in range, visible (not occluded) from the LiDAR
// and inside the camera image and visible from the camera are counted.

struct EdgeAnalysisOptions {
  double sample_spacing_m = 0.05;      ///< along each candidate edge
  double lidar_fov_h_deg = 70.4;       ///< Avia, full angles about the LiDAR x axis (elliptical outline)
  double lidar_fov_v_deg = 77.2;
  double min_range_m = 1.0, max_range_m = 40.0;
  double crease_angle_deg = 25.0;      ///< normal change that makes a crease
  double depth_jump_m = 0.3;           ///< plus depth_jump_per_m * range: a larger step is a discontinuity
  double depth_jump_per_m = 0.02;
  double plane_patch_m = 0.15;         ///< plus plane_patch_per_m * range: both faces of a crease must extend
  double plane_patch_per_m = 0.01;     ///<   this far on the surface, beyond the edge
  double plane_patch_min_rad = 0.005;  ///< and subtend at least this angle across the view ray
  double min_texture_contrast = 0.15;  ///< sRGB luminance step a texture edge needs
  double image_margin_px = 5.0;
  double min_edge_length_m = 0.2;      ///< an edge counts in a class when at least this much of it is of that class
  bool per_edge = false;               ///< also report each candidate edge's lengths (SceneEdgeStats::edges)
  void check() const;
};

struct EdgeClassStats {
  std::size_t edges = 0;   ///< candidate edges with at least one counted sample
  double length_m = 0.0;   ///< visible length, metres
};

struct SceneEdgeStats {
  EdgeClassStats crease_convex, crease_concave, silhouette, texture;
  EdgeClassStats narrow;          ///< geometric edges next to a face too narrow for a plane fit (not counted)
  std::size_t samples = 0, samples_in_view = 0;
  /// Constraint on the extrinsic from all counted edges: eigenvalues (ascending) of the 6x6 normal
  /// matrix of point-to-line residuals in the image (the paper's Eq. (12) shape), perturbation in
  /// (rotation rad, translation scaled by the mean range), normalised by the largest.
  Eigen::Matrix<double, 6, 1> constraint_eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
  int constrained_dof = 0;        ///< eigenvalues above 1e-3 of the largest
  double seconds = 0.0;
  /// With EdgeAnalysisOptions::per_edge: per candidate (index into GeneratedScene::edges) the length
  /// counted as convex, concave, silhouette, narrow, texture (metres).
  std::vector<std::array<double, 5>> edges;
  double creaseLength() const { return crease_convex.length_m + crease_concave.length_m; }
  double totalLength() const { return creaseLength() + silhouette.length_m + texture.length_m; }
};

SceneEdgeStats analyzeEdges(const GeneratedScene& scene, const EdgeAnalysisOptions& options = {});
/// JSON object (lengths in metres) and a short table for terminals.
std::string edgeStatsJson(const SceneEdgeStats& stats);
std::string formatEdgeStats(const SceneEdgeStats& stats);

}  // namespace mfcalib::sim

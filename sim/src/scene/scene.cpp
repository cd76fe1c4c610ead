// Scene: load (glTF + rig) and the Embree front end. One device and one BVH per scene, built once;
// queries are const and thread-safe. Batches are traced as 16-wide packets (rtcIntersect16): the
// sub-rays of a LiDAR pulse and the samples of a camera pixel are coherent, and Embree's packet
// kernels amortise the BVH traversal over them. Small remainders go through rtcIntersect1.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "scene/embree_rays.hpp"
#include "scene/internal.hpp"
#include "scene/unit_lanes.hpp"

namespace mfcalib::sim {
namespace {

namespace fs = std::filesystem;

constexpr size_t kPacket = 16;
static_assert(kPacket == detail::kLanes16, "normaliseLanes works on whole packets");
/// Below this many rays a packet is not worth it (rtcIntersect1 per ray).
constexpr size_t kMinPacket = 4;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void embreeErrorToString(void* user, RTCError code, const char* message) {
  auto* s = static_cast<std::string*>(user);
  if (s->empty()) *s = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
}

void buildBvh(const fs::path& file, const detail::SceneData& d, RTCDevice* device, RTCScene* scene) {
  static thread_local std::string embree_error;  // filled by the callback during the build
  embree_error.clear();
  *device = rtcNewDevice(nullptr);
  if (*device == nullptr) throw Error(file, "cannot create an Embree device");
  rtcSetDeviceErrorFunction(*device, &embreeErrorToString, &embree_error);
  RTCGeometry geom = rtcNewGeometry(*device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree allocates (and pads) the buffers itself, so its SIMD loads past the last vertex are safe.
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), d.positions.size()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), d.indices.size() / 3));
  if (v == nullptr || idx == nullptr) {
    rtcReleaseGeometry(geom);
    throw Error(file, "Embree cannot allocate the geometry buffers (" + embree_error + ")");
  }
  for (size_t i = 0; i < d.positions.size(); ++i) {
    v[3 * i + 0] = d.positions[i].x();
    v[3 * i + 1] = d.positions[i].y();
    v[3 * i + 2] = d.positions[i].z();
  }
  std::copy(d.indices.begin(), d.indices.end(), idx);
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(geom);
  *scene = rtcNewScene(*device);
  rtcSetSceneBuildQuality(*scene, RTC_BUILD_QUALITY_HIGH);
  // Robust: no leaks through shared edges. Context filters: only the probe rays of checkRayCost
  // use one (every other query passes none).
  rtcSetSceneFlags(*scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcAttachGeometryByID(*scene, geom, 0);
  rtcReleaseGeometry(geom);
  rtcCommitScene(*scene);
  if (!embree_error.empty()) throw Error(file, "cannot build the BVH: " + embree_error);
  rtcSetDeviceErrorFunction(*device, nullptr, nullptr);
}

/// Can Embree see the ray whose direction's squared norm is n2? Not with a zero or non-finite
/// direction, a non-finite origin, or a NaN or empty [tnear, tfar] interval.
inline bool traceableRay(const Ray& r, float n2) {
  if (!(n2 > 0.0f) || !std::isfinite(n2)) return false;
  return r.origin.allFinite() && r.tnear >= 0.0f && r.tnear <= r.tfar;
}

/// Normalised direction (metres along it = Embree's t); false for a ray Embree must not see.
inline bool traceableDirection(const Ray& r, Eigen::Vector3f* d) {
  const float n2 = r.direction.squaredNorm();
  if (!traceableRay(r, n2)) return false;
  *d = r.direction / std::sqrt(n2);
  return true;
}

/// The hit's fields, given its geometric normal's squared norm n2 and the normal divided by sqrt(n2)
/// (ux, uy, uz): the unit normal facing the ray (-dir for a degenerate one), uv, ids.
inline void finishHitUnit(const detail::SceneData& d, const Eigen::Vector3f& dir, float tfar, float n2, float ux,
                          float uy, float uz, float u, float v, unsigned prim, Hit* h) {
  h->hit = true;
  h->distance = tfar;
  Eigen::Vector3f n = n2 > 0.0f ? Eigen::Vector3f(ux, uy, uz) : Eigen::Vector3f(-dir);
  if (n.dot(dir) > 0.0f) n = -n;
  h->normal = n;
  const unsigned* t = &d.indices[3 * static_cast<size_t>(prim)];
  h->uv = (1.0f - u - v) * d.uvs[t[0]] + u * d.uvs[t[1]] + v * d.uvs[t[2]];
  h->object_id = d.tri_object[prim];
  h->material_id = d.tri_material[prim];
  h->primitive_id = prim;
}

inline void finishHit(const detail::SceneData& d, const Eigen::Vector3f& dir, float tfar, float ngx,
                      float ngy, float ngz, float u, float v, unsigned prim, Hit* h) {
  const float n2 = Eigen::Vector3f(ngx, ngy, ngz).squaredNorm(), len = std::sqrt(n2);
  finishHitUnit(d, dir, tfar, n2, ngx / len, ngy / len, ngz / len, u, v, prim, h);
}

}  // namespace

void SceneLoadOptions::check() const {
  if (!rig_yaml.empty()) (void)regularFileSize(rig_yaml, "a rig YAML");  // names a FIFO, a loop, a folder
}

Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;
Scene::~Scene() = default;

Scene Scene::load(const fs::path& file, const SceneLoadOptions& options) {
  options.check();
  // A scene can still ask for more memory than there is (a large but legal one): std::bad_alloc
  // and any library exception become one line naming the file.
  return withFileErrors(file, [&] { return loadUnguarded(file, options); });
}

Scene Scene::loadUnguarded(const fs::path& file, const SceneLoadOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto impl = std::make_unique<Impl>();
  impl->data = detail::loadGltf(file);
  detail::SceneData& d = impl->data;
  fs::path rig_file = options.rig_yaml;
  if (rig_file.empty()) {
    fs::path beside = file;
    beside.replace_extension(".rig.yaml");
    std::error_code ec;
    if (fs::is_regular_file(beside, ec)) rig_file = beside;
  }
  if (!rig_file.empty()) detail::applyRigYaml(rig_file, &d.rig, &d.rig_has_lidar, &d.rig_has_camera);
  d.rig.valid = d.rig_has_lidar && d.rig_has_camera;
  if (options.require_rig && !d.rig.valid) {
    const std::string missing = !d.rig_has_lidar && !d.rig_has_camera ? "no sensor rig"
                                : !d.rig_has_lidar ? "no LiDAR pose" : "no camera pose";
    fs::path beside = file;
    beside.replace_extension(".rig.yaml");
    throw Error(file, missing + ": add nodes named 'lidar' and 'camera', or a rig YAML (" +
                          beside.filename().string() + ")");
  }
  d.stats.load_seconds = secondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  buildBvh(file, impl->data, &impl->device, &impl->scene);
  d.stats.bvh_seconds = secondsSince(t1);
  detail::checkRayCost(file, impl->data, impl->scene, &d.stats);
  return Scene(std::move(impl));
}

void Scene::intersect(const Ray* rays, Hit* hits, std::size_t count) const {
  const detail::SceneData& d = impl_->data;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  size_t i = 0;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacket];
  Eigen::Vector3f dirs[kPacket];
  alignas(16) float x[kPacket], y[kPacket], z[kPacket], n2[kPacket];
  while (i + kMinPacket <= count) {
    const size_t n = std::min(kPacket, count - i);
    // traceableDirection's unit vectors, four lanes at a time (unit_lanes.hpp: the same bits).
    for (size_t k = 0; k < kPacket; ++k) {
      const Eigen::Vector3f& v = k < n ? rays[i + k].direction : Eigen::Vector3f::UnitX();
      x[k] = v.x();
      y[k] = v.y();
      z[k] = v.z();
    }
    detail::normaliseLanes(x, y, z, n2);
    for (size_t k = 0; k < kPacket; ++k) {
      valid[k] = 0;
      if (k < n) hits[i + k] = Hit{};
      detail::clearHit(rh.hit, k);
      if (k >= n || !traceableRay(rays[i + k], n2[k])) {
        detail::deactivateLane(rh.ray, k);
        continue;
      }
      valid[k] = -1;
      dirs[k] = Eigen::Vector3f(x[k], y[k], z[k]);
      detail::packRay(rh.ray, k, rays[i + k], dirs[k]);
    }
    rtcIntersect16(valid, impl_->scene, &ctx, &rh);
    // finishHit's unit normals, four lanes at a time.
    std::copy_n(rh.hit.Ng_x, kPacket, x);
    std::copy_n(rh.hit.Ng_y, kPacket, y);
    std::copy_n(rh.hit.Ng_z, kPacket, z);
    detail::normaliseLanes(x, y, z, n2);
    for (size_t k = 0; k < n; ++k) {
      if (valid[k] == 0 || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
      finishHitUnit(d, dirs[k], rh.ray.tfar[k], n2[k], x[k], y[k], z[k], rh.hit.u[k], rh.hit.v[k],
                    rh.hit.primID[k], &hits[i + k]);
    }
    i += n;
  }
  for (; i < count; ++i) {
    hits[i] = Hit{};
    Eigen::Vector3f dir;
    if (!traceableDirection(rays[i], &dir)) continue;
    RTCRayHit r1;
    detail::packRay(r1.ray, rays[i], dir);
    detail::clearHit(r1.hit);
    rtcIntersect1(impl_->scene, &ctx, &r1);
    if (r1.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    finishHit(d, dir, r1.ray.tfar, r1.hit.Ng_x, r1.hit.Ng_y, r1.hit.Ng_z, r1.hit.u, r1.hit.v, r1.hit.primID,
              &hits[i]);
  }
}

void Scene::occluded(const Ray* rays, bool* blocked, std::size_t count) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;  // shadow rays from scattered hit points
  size_t i = 0;
  alignas(64) RTCRay16 r;
  alignas(64) int valid[kPacket];
  while (i + kMinPacket <= count) {
    const size_t n = std::min(kPacket, count - i);
    for (size_t k = 0; k < kPacket; ++k) {
      valid[k] = 0;
      Eigen::Vector3f dir;
      if (k < n) blocked[i + k] = false;
      if (k >= n || !traceableDirection(rays[i + k], &dir)) {
        detail::deactivateLane(r, k);
        continue;
      }
      valid[k] = -1;
      detail::packRay(r, k, rays[i + k], dir);
    }
    rtcOccluded16(valid, impl_->scene, &ctx, &r);
    for (size_t k = 0; k < n; ++k) {
      if (valid[k] != 0) blocked[i + k] = r.tfar[k] < 0.0f;  // Embree sets tfar = -inf when blocked
    }
    i += n;
  }
  for (; i < count; ++i) {
    blocked[i] = false;
    Eigen::Vector3f dir;
    if (!traceableDirection(rays[i], &dir)) continue;
    RTCRay r1;
    detail::packRay(r1, rays[i], dir);
    rtcOccluded1(impl_->scene, &ctx, &r1);
    blocked[i] = r1.tfar < 0.0f;
  }
}

const Rig& Scene::rig() const { return impl_->data.rig; }
const SceneStats& Scene::stats() const { return impl_->data.stats; }
Eigen::AlignedBox3f Scene::bounds() const { return impl_->data.bounds; }
const std::vector<std::string>& Scene::objectNames() const { return impl_->data.object_names; }
void* Scene::embreeScene() const { return impl_->scene; }

}  // namespace mfcalib::sim

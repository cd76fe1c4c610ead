#pragma once
// Private: the simulator's rays written into Embree's ray structures, one way for every caller
// (Scene::intersect and Scene::occluded, scene.cpp; the throughput probe, embree_probe.cpp), so that
// the probe traces exactly what the simulator traces.
#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <cstddef>

#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim::detail {

/// Lane k of a packet's rays (RTCRay16, RTCRayNt<16>, ...): `r`'s origin and interval along the
/// unit direction `dir` (metres along it = Embree's t), every mask bit, id k.
template <class PacketRay>
inline void packRay(PacketRay& p, std::size_t k, const Ray& r, const Eigen::Vector3f& dir) {
  p.org_x[k] = r.origin.x();
  p.org_y[k] = r.origin.y();
  p.org_z[k] = r.origin.z();
  p.dir_x[k] = dir.x();
  p.dir_y[k] = dir.y();
  p.dir_z[k] = dir.z();
  p.tnear[k] = r.tnear;
  p.tfar[k] = r.tfar;
  p.time[k] = 0.0f;
  p.mask[k] = 0xFFFFFFFFu;
  p.id[k] = static_cast<unsigned>(k);
  p.flags[k] = 0;
}

/// One ray (rtcIntersect1, rtcOccluded1), id 0.
inline void packRay(RTCRay& q, const Ray& r, const Eigen::Vector3f& dir) {
  q.org_x = r.origin.x();
  q.org_y = r.origin.y();
  q.org_z = r.origin.z();
  q.dir_x = dir.x();
  q.dir_y = dir.y();
  q.dir_z = dir.z();
  q.tnear = r.tnear;
  q.tfar = r.tfar;
  q.time = 0.0f;
  q.mask = 0xFFFFFFFFu;
  q.id = 0;
  q.flags = 0;
}

/// Marks lane k of a packet inactive in the ray itself, not only in the valid mask. Where the CPU
/// has no native 16-wide kernels (AVX2: measured on an AMD EPYC), Embree 3.13 traces rtcIntersect16
/// and rtcOccluded16 through its ray-stream filter, which ignores the mask and takes a lane as
/// active when tnear <= tfar; a stale or uninitialised lane then reaches the kernels (and Debian's
/// build asserts on it). A finite ray with tnear > tfar is skipped on every path.
template <class PacketRay>
inline void deactivateLane(PacketRay& p, std::size_t k) {
  p.org_x[k] = p.org_y[k] = p.org_z[k] = 0.0f;
  p.dir_x[k] = p.dir_y[k] = 0.0f;
  p.dir_z[k] = 1.0f;
  p.tnear[k] = 1.0f;
  p.tfar[k] = 0.0f;
  p.time[k] = 0.0f;
  p.mask[k] = 0u;
  p.id[k] = static_cast<unsigned>(k);
  p.flags[k] = 0;
}

/// Lane k of a packet's hits (RTCHit16, RTCHitNt<16>, ...) before tracing: no geometry, no instance.
template <class PacketHit>
inline void clearHit(PacketHit& h, std::size_t k) {
  h.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  h.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
}

/// One hit before tracing.
inline void clearHit(RTCHit& h) {
  h.geomID = RTC_INVALID_GEOMETRY_ID;
  h.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace mfcalib::sim::detail

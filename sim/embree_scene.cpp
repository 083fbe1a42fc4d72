#include "sim/embree_scene.h"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace palletlab::sim {
namespace {

void ReportEmbreeError(void* /*user*/, RTCError code, const char* message) {
  spdlog::error("Embree error {}: {}", static_cast<int>(code), message ? message : "");
}

bool IsUsable(const cad::TriangleMesh& mesh, const Eigen::Vector3i& t) {
  const int n = static_cast<int>(mesh.vertices_mm.size());
  for (int k = 0; k < 3; ++k) {
    if (t[k] < 0 || t[k] >= n || !mesh.vertices_mm[t[k]].allFinite()) return false;
  }
  const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
  return (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a).squaredNorm() > 0.0;
}

// Out of line and cold, so that CheckRay, which runs for every ray, inlines into its callers.
[[noreturn, gnu::noinline, gnu::cold]] void ThrowInvalidRay() {
  throw std::invalid_argument(
      "EmbreeScene: invalid ray (non-finite, zero direction or t_near < 0)");
}

inline void CheckRay(const Ray& ray) {
  if (!ray.origin_mm.allFinite() || !ray.direction.allFinite() ||
      ray.direction.squaredNorm() == 0.0 || !(ray.t_near >= 0.0) || std::isnan(ray.t_far)) {
    ThrowInvalidRay();
  }
}

// Embree's float ray of `ray`, written straight into `r` (Embree's own layout).
// Embree loads the ray as 16-byte words (origin and t_near, direction and time, t_far to flags),
// so each word is stored whole, here in one SSE store: a word written as several smaller stores
// (a struct built field by field, then copied) cannot be store-forwarded to Embree's load, a
// stall of some 15 cycles per ray. Hand-written with SSE2 intrinsics (the x86-64 baseline)
// because the compiler does not merge the stores itself.
void StoreEmbreeRay(const Ray& ray, RTCRay& r) {
  // Embree needs a finite-or-infinite float; clamp doubles beyond float range to infinity.
  const float t_far =
      ray.t_far > 3.0e38 ? std::numeric_limits<float>::infinity() : static_cast<float>(ray.t_far);
#if defined(__SSE2__)
  static_assert(offsetof(RTCRay, tnear) == offsetof(RTCRay, org_x) + 12 &&
                offsetof(RTCRay, time) == offsetof(RTCRay, dir_x) + 12 &&
                offsetof(RTCRay, flags) == offsetof(RTCRay, tfar) + 12 && alignof(RTCRay) >= 16);
  const __m128 org_xy = _mm_cvtpd_ps(_mm_loadu_pd(ray.origin_mm.data()));
  const __m128 org_zt = _mm_cvtpd_ps(_mm_set_pd(ray.t_near, ray.origin_mm.z()));
  _mm_store_ps(&r.org_x, _mm_movelh_ps(org_xy, org_zt));
  const __m128 dir_xy = _mm_cvtpd_ps(_mm_loadu_pd(ray.direction.data()));
  const __m128 dir_z0 = _mm_cvtpd_ps(_mm_set_pd(0.0, ray.direction.z()));  // time 0
  _mm_store_ps(&r.dir_x, _mm_movelh_ps(dir_xy, dir_z0));
  // t_far, mask (all), id 0, flags 0.
  _mm_store_ps(&r.tfar, _mm_castsi128_ps(_mm_setr_epi32(std::bit_cast<int>(t_far), -1, 0, 0)));
#else
  r = RTCRay{};
  r.org_x = static_cast<float>(ray.origin_mm.x());
  r.org_y = static_cast<float>(ray.origin_mm.y());
  r.org_z = static_cast<float>(ray.origin_mm.z());
  r.dir_x = static_cast<float>(ray.direction.x());
  r.dir_y = static_cast<float>(ray.direction.y());
  r.dir_z = static_cast<float>(ray.direction.z());
  r.tnear = static_cast<float>(ray.t_near);
  r.tfar = t_far;
  r.mask = 0xFFFFFFFFu;
  r.flags = 0;
#endif
}

// StoreEmbreeRay plus a hit record with no geometry (as RTCRayHit{} with invalid geomID and
// instID[0]), in whole 16-byte words too.
void StoreEmbreeRayHit(const Ray& ray, RTCRayHit& rayhit) {
  StoreEmbreeRay(ray, rayhit.ray);
#if defined(__SSE2__)
  static_assert(sizeof(RTCHit) == 32 && offsetof(RTCHit, v) == 16 &&
                offsetof(RTCHit, instID) == 28 && offsetof(RTCRayHit, hit) % 16 == 0);
  _mm_store_ps(&rayhit.hit.Ng_x, _mm_setzero_ps());  // Ng, u
  // v 0, primID 0, geomID and instID[0] invalid.
  _mm_store_ps(&rayhit.hit.v,
               _mm_castsi128_ps(_mm_setr_epi32(0,
                                               0,
                                               static_cast<int>(RTC_INVALID_GEOMETRY_ID),
                                               static_cast<int>(RTC_INVALID_GEOMETRY_ID))));
#else
  rayhit.hit = RTCHit{};
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
#endif
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> mesh_scenes;
  std::vector<cad::TriangleMesh> meshes;           // cleaned copies, part frame
  std::vector<std::vector<int>> kept_to_original;  // per mesh: Embree primID -> triangle
  // Per mesh, per Embree primID: the triangle's plane in the part frame, unit normal n and offset
  // n · a (double), so a hit's normal and depth need one rotation instead of three transforms.
  std::vector<std::vector<Eigen::Vector4d>> planes;
  std::vector<int> instance_mesh;  // per instance: mesh id
  std::vector<Eigen::Isometry3d> instance_world_from_part;
  EmbreeSceneStats stats;
  bool committed = false;

  // The hit of `ray` that Embree reported in `rayhit`, refined in double precision.
  // `refine_t` false: t is Embree's float tfar (see IntersectUnrefined).
  std::optional<RayHit> Refine(const Ray& ray, const RTCRayHit& rayhit, bool refine_t = true) const;
  // The closest hit of one (checked) ray, as Embree reports it.
  RTCRayHit TraceClosest(const Ray& ray) const {
    CheckRay(ray);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rayhit;
    StoreEmbreeRayHit(ray, rayhit);
    rtcIntersect1(top, &context, &rayhit);
    return rayhit;
  }
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr)
    throw std::runtime_error("EmbreeScene: cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, ReportEmbreeError, nullptr);
  impl_->top = rtcNewScene(impl_->device);
}

EmbreeScene::~EmbreeScene() {
  for (RTCScene s : impl_->mesh_scenes) rtcReleaseScene(s);
  if (impl_->top) rtcReleaseScene(impl_->top);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

int EmbreeScene::AddMesh(const cad::TriangleMesh& mesh) {
  if (impl_->committed) throw std::logic_error("EmbreeScene::AddMesh after Commit");
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(mesh.triangles.size()); ++i) {
    if (IsUsable(mesh, mesh.triangles[i])) kept.push_back(i);
  }
  const int dropped = static_cast<int>(mesh.triangles.size() - kept.size());
  if (kept.empty())
    throw std::invalid_argument("EmbreeScene::AddMesh: the mesh has no usable triangle");
  if (dropped > 0) spdlog::warn("EmbreeScene: dropped {} degenerate triangles of a mesh", dropped);
  impl_->stats.dropped_triangles += dropped;

  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry,
                                                               RTC_BUFFER_TYPE_VERTEX,
                                                               0,
                                                               RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float),
                                                               mesh.vertices_mm.size()));
  for (size_t i = 0; i < mesh.vertices_mm.size(); ++i) {
    // Non-finite vertices are only referenced by dropped triangles; zero them for Embree.
    const Eigen::Vector3d v =
        mesh.vertices_mm[i].allFinite() ? mesh.vertices_mm[i] : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(v[k]);
  }
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), kept.size()));
  for (size_t i = 0; i < kept.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      indices[3 * i + k] = static_cast<unsigned>(mesh.triangles[kept[i]][k]);
  }
  rtcCommitGeometry(geometry);
  RTCScene scene = rtcNewScene(impl_->device);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);

  impl_->mesh_scenes.push_back(scene);
  impl_->meshes.push_back(mesh);
  std::vector<Eigen::Vector4d> planes;
  planes.reserve(kept.size());
  for (const int i : kept) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
    const Eigen::Vector3d n =
        (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a).normalized();
    planes.emplace_back(n.x(), n.y(), n.z(), n.dot(a));
  }
  impl_->planes.push_back(std::move(planes));
  impl_->kept_to_original.push_back(std::move(kept));
  ++impl_->stats.meshes;
  return static_cast<int>(impl_->meshes.size()) - 1;
}

int EmbreeScene::AddInstance(int mesh_id, const Eigen::Isometry3d& world_from_part) {
  if (impl_->committed) throw std::logic_error("EmbreeScene::AddInstance after Commit");
  if (mesh_id < 0 || mesh_id >= static_cast<int>(impl_->meshes.size())) {
    throw std::invalid_argument("EmbreeScene::AddInstance: unknown mesh id " +
                                std::to_string(mesh_id));
  }
  if (!world_from_part.matrix().allFinite()) {
    throw std::invalid_argument("EmbreeScene::AddInstance: non-finite transform");
  }
  RTCGeometry instance = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, impl_->mesh_scenes[mesh_id]);
  Eigen::Matrix<float, 3, 4> affine = world_from_part.matrix().topRows<3>().cast<float>();
  // Column-major 3×4, as Eigen stores it.
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, affine.data());
  rtcCommitGeometry(instance);
  const unsigned id = rtcAttachGeometry(impl_->top, instance);
  rtcReleaseGeometry(instance);
  impl_->instance_mesh.push_back(mesh_id);
  impl_->instance_world_from_part.push_back(world_from_part);
  ++impl_->stats.instances;
  return static_cast<int>(id);
}

void EmbreeScene::Commit() {
  rtcCommitScene(impl_->top);
  impl_->committed = true;
}

std::optional<RayHit> EmbreeScene::Intersect(const Ray& ray) const {
  if (!impl_->committed) throw std::logic_error("EmbreeScene::Intersect before Commit");
  return impl_->Refine(ray, impl_->TraceClosest(ray));
}

std::optional<RayHit> EmbreeScene::IntersectUnrefined(const Ray& ray) const {
  if (!impl_->committed) throw std::logic_error("EmbreeScene::IntersectUnrefined before Commit");
  return impl_->Refine(ray, impl_->TraceClosest(ray), false);
}

void EmbreeScene::IntersectCoherent(std::span<const Ray> rays,
                                    std::span<std::optional<RayHit>> hits,
                                    bool refine_t) const {
  if (!impl_->committed) throw std::logic_error("EmbreeScene::IntersectCoherent before Commit");
  if (rays.size() != hits.size())
    throw std::invalid_argument("EmbreeScene::IntersectCoherent: rays and hits differ in size");
  for (const Ray& ray : rays) CheckRay(ray);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  // On the stack, in batches: no heap memory per call.
  constexpr size_t kBatch = 64;
  std::array<RTCRayHit, kBatch> batch;
  for (size_t first = 0; first < rays.size(); first += kBatch) {
    const size_t n = std::min(kBatch, rays.size() - first);
    for (size_t i = 0; i < n; ++i) {
      StoreEmbreeRayHit(rays[first + i], batch[i]);
    }
    rtcIntersect1M(impl_->top, &context, batch.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
    for (size_t i = 0; i < n; ++i)
      hits[first + i] = impl_->Refine(rays[first + i], batch[i], refine_t);
  }
}

std::optional<RayHit> EmbreeScene::Impl::Refine(const Ray& ray,
                                                const RTCRayHit& rayhit,
                                                bool refine_t) const {
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

  const int instance = static_cast<int>(rayhit.hit.instID[0]);
  const int mesh_id = instance_mesh[instance];
  const Eigen::Isometry3d& world_from_part = instance_world_from_part[instance];

  // Embree works in float; recompute the normal and the ray parameter in double against the
  // triangle's plane so depth keeps double precision. In the world frame the plane n · x = c
  // becomes (R n) · y = c + (R n) · T.
  const Eigen::Vector4d& plane = planes[mesh_id][rayhit.hit.primID];
  RayHit hit;
  hit.instance = instance;
  hit.triangle = kept_to_original[mesh_id][rayhit.hit.primID];
  hit.normal_world = world_from_part.linear() * plane.head<3>();
  hit.u = rayhit.hit.u;
  hit.v = rayhit.hit.v;
  if (!refine_t) {
    hit.t = static_cast<double>(rayhit.ray.tfar);
    return hit;
  }
  const double offset = plane[3] + hit.normal_world.dot(world_from_part.translation());
  const double denominator = hit.normal_world.dot(ray.direction);
  hit.t = std::abs(denominator) > 1e-12
              ? (offset - hit.normal_world.dot(ray.origin_mm)) / denominator
              : static_cast<double>(rayhit.ray.tfar);
  return hit;
}

bool EmbreeScene::Occluded(const Ray& ray) const {
  if (!impl_->committed) throw std::logic_error("EmbreeScene::Occluded before Commit");
  CheckRay(ray);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  StoreEmbreeRay(ray, r);
  rtcOccluded1(impl_->top, &context, &r);
  return r.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

std::int64_t EmbreeScene::CountHits(std::span<const Ray> rays,
                                    bool occlusion,
                                    int coherent_batch) const {
  if (!impl_->committed) throw std::logic_error("EmbreeScene::CountHits before Commit");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  std::int64_t hits = 0;
  if (!occlusion && coherent_batch > 0) {
    // As IntersectCoherent traces a pixel's camera rays: rtcIntersect1M flagged coherent.
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    constexpr size_t kBatch = 64;
    std::array<RTCRayHit, kBatch> batch;
    const size_t step = std::min(kBatch, static_cast<size_t>(coherent_batch));
    for (size_t first = 0; first < rays.size(); first += step) {
      const size_t n = std::min(step, rays.size() - first);
      for (size_t i = 0; i < n; ++i) StoreEmbreeRayHit(rays[first + i], batch[i]);
      rtcIntersect1M(
          impl_->top, &context, batch.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
      for (size_t i = 0; i < n; ++i) hits += batch[i].hit.geomID != RTC_INVALID_GEOMETRY_ID ? 1 : 0;
    }
    return hits;
  }
  for (const Ray& ray : rays) {
    if (occlusion) {
      RTCRay r;
      StoreEmbreeRay(ray, r);
      rtcOccluded1(impl_->top, &context, &r);
      hits += r.tfar < 0.0f ? 1 : 0;
    } else {
      RTCRayHit rayhit;
      StoreEmbreeRayHit(ray, rayhit);
      rtcIntersect1(impl_->top, &context, &rayhit);
      hits += rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID ? 1 : 0;
    }
  }
  return hits;
}

EmbreeSceneStats EmbreeScene::Stats() const { return impl_->stats; }

std::string EmbreeVersion() {
  RTCDevice device = rtcNewDevice(nullptr);
  if (device == nullptr) return "unavailable";
  const ssize_t major = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MAJOR);
  const ssize_t minor = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_MINOR);
  const ssize_t patch = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION_PATCH);
  rtcReleaseDevice(device);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

}  // namespace palletlab::sim

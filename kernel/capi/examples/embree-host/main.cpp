// sss-embree-render: the hybrid Monte Carlo subsurface renderer of `sss render` as a C++
// host of the kernel's C ABI, with Embree 3 answering every geometric query.
//
//   sss-embree-render SCENE.toml [--method mc|hybrid] [--spp N] [--seed S] --out FILE.pfm
//                     [--resolution W H] [--threads T]
//
// It reads the TOML scenes of `sss render` (a pinhole camera, point lights, one closed
// translucent mesh from an OBJ file or the built-in bunny, a homogeneous material, the
// render settings) and follows the harness's integrator (harness/src/render/):
//
// * per camera sample, the stream sss_stream_init(seed, sample * pixels + pixel); two ξ
//   place the sample in the pixel (box filter);
// * the camera ray's entry point (the nearest front-facing hit), refraction into the
//   medium (sss_refract_in), then the kernel's eye walk (sss_eye_walk) with next-event
//   estimation through the straight-line light connection and, for the hybrid, the
//   kernel's probe hand-off (SSS_HANDOFF_PROBE) over Embree's probe segments;
// * the radiance that leaves is directional / η² + diffuse;
// * at η = 1 with exact transport (the default), light that crosses other parts of the
//   medium on its way is attenuated by e^(−σt L) over its length inside, and a path that
//   leaves the medium goes on in a straight line and may enter it again;
// * shadow-ray roulette with the scene's transmittance floor (default 0.1).
//
// Embree answers: rtcIntersect1 with an intersection filter for the exits (the nearest
// crossing running out of the medium), the camera rays and re-entries (the nearest
// crossing running in) and the probe segments (every crossing); rtcOccluded1 for shadow
// rays; rtcPointQuery for the core test and the closest point.
//
// Pixels are rendered on `--threads` std::threads (default: every core); every sample
// has its own stream, so the image does not depend on the thread count.

#include <embree3/rtcore.h>

#define TINYOBJLOADER_USE_FLOAT
#include <tiny_obj_loader.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "sss.h"

namespace {

// ------------------------------------------------------------------------------ vectors

struct V3 {
    float x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
V3 operator*(V3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
V3 operator/(V3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
float length(V3 a) { return std::sqrt(dot(a, a)); }
V3 normalize(V3 a) { return a / length(a); }
SssVec3 to_c(V3 a) { return {a.x, a.y, a.z}; }
V3 from_c(SssVec3 a) { return {a.x, a.y, a.z}; }

struct Hit {
    V3 point, normal;
    float distance = 0;
};

SssSurfacePoint to_c(const Hit &h) { return {to_c(h.point), to_c(h.normal), h.distance}; }

[[noreturn]] void fail(const std::string &message) { throw std::runtime_error(message); }

// --------------------------------------------------------------------------------- mesh

struct Mesh {
    std::vector<V3> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
};

Mesh load_obj(const std::string &path) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) fail("cannot read " + path + ": " + reader.Error());
    const auto &attrib = reader.GetAttrib();
    Mesh mesh;
    for (size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
        mesh.positions.push_back({attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]});
    for (const auto &shape : reader.GetShapes()) {
        const auto &idx = shape.mesh.indices;
        for (size_t i = 0; i + 2 < idx.size(); i += 3)
            mesh.triangles.push_back({uint32_t(idx[i].vertex_index), uint32_t(idx[i + 1].vertex_index),
                                      uint32_t(idx[i + 2].vertex_index)});
    }
    return mesh;
}

// OFF: "OFF", then "nv nf ne", nv lines of x y z, nf lines of "k i0 i1 ... i(k-1)" (fans).
Mesh load_off(const std::string &path) {
    std::ifstream in(path);
    if (!in) fail("cannot read " + path);
    std::vector<std::string> tokens;
    std::string line;
    while (std::getline(in, line)) {
        auto hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        std::string w;
        while (words >> w) tokens.push_back(w);
    }
    size_t at = 0;
    auto next = [&]() -> const std::string & {
        if (at >= tokens.size()) fail(path + ": truncated OFF file");
        return tokens[at++];
    };
    if (next() != "OFF") fail(path + ": not an OFF file");
    size_t nv = std::stoul(next()), nf = std::stoul(next());
    next();
    Mesh mesh;
    for (size_t i = 0; i < nv; i++) {
        float x = std::stof(next()), y = std::stof(next()), z = std::stof(next());
        mesh.positions.push_back({x, y, z});
    }
    for (size_t f = 0; f < nf; f++) {
        size_t k = std::stoul(next());
        std::vector<uint32_t> v(k);
        for (auto &i : v) i = uint32_t(std::stoul(next()));
        for (size_t j = 1; j + 1 < k; j++) mesh.triangles.push_back({v[0], v[j], v[j + 1]});
    }
    return mesh;
}

// Orients a closed mesh outward as a whole (positive signed volume).
void orient_outward(Mesh &mesh) {
    double volume = 0;
    for (const auto &t : mesh.triangles) {
        V3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        volume += double(dot(a, cross(b, c)));
    }
    if (volume < 0)
        for (auto &t : mesh.triangles) std::swap(t[1], t[2]);
}

// ------------------------------------------------------------------------------- scene

struct Scene {
    std::string name;
    // Camera.
    V3 position, forward, right, up;
    float tan_half_fov = 0;
    uint32_t width = 0, height = 0;
    // Point lights.
    struct Light {
        V3 position;
        float intensity[3];
    };
    std::vector<Light> lights;
    Mesh mesh;
    // Material, per channel.
    float sigma_a[3], sigma_s[3], g[3], eta[3];
    bool grey = true;
    // Render settings.
    uint32_t method = SSS_METHOD_HYBRID_PAPER;
    uint32_t spp = 16;
    uint64_t seed = 1;
    uint32_t max_events = 100000;
    float shadow_floor = 0.1f;
    bool exact_transport = true;
};

V3 vec3(const toml::node_view<const toml::node> &node, const std::string &what) {
    const toml::array *a = node.as_array();
    if (!a || a->size() != 3) fail(what + ": expected an array of three numbers");
    V3 v;
    float *f[3] = {&v.x, &v.y, &v.z};
    for (size_t i = 0; i < 3; i++) {
        auto x = (*a)[i].value<double>();
        if (!x) fail(what + ": expected numbers");
        *f[i] = float(*x);
    }
    return v;
}

// A number or an array of three (per RGB channel).
void rgb(const toml::node_view<const toml::node> &node, const std::string &what, float out[3]) {
    if (auto x = node.value<double>()) {
        out[0] = out[1] = out[2] = float(*x);
        return;
    }
    V3 v = vec3(node, what);
    out[0] = v.x, out[1] = v.y, out[2] = v.z;
}

Scene load_scene(const std::string &path) {
    toml::table file;
    try {
        file = toml::parse_file(path);
    } catch (const toml::parse_error &e) {
        std::ostringstream s;
        s << path << ": " << e.description();
        fail(s.str());
    }
    const toml::table &root = file;
    Scene scene;
    scene.name = path;
    auto cam = root["camera"];
    if (cam["kind"].value_or(std::string("pinhole")) != "pinhole") fail("camera: only kind = \"pinhole\"");
    scene.position = vec3(cam["position"], "camera position");
    V3 look_at = vec3(cam["look_at"], "camera look_at");
    V3 up = vec3(cam["up"], "camera up");
    double fov = cam["fov_deg"].value_or(0.0);
    if (!(fov > 0 && fov < 180)) fail("camera fov_deg: expected degrees in (0, 180)");
    scene.tan_half_fov = float(std::tan(fov * M_PI / 180.0 / 2.0));
    const toml::array *res = cam["resolution"].as_array();
    if (!res || res->size() != 2) fail("camera resolution: expected [width, height]");
    scene.width = uint32_t((*res)[0].value_or(0));
    scene.height = uint32_t((*res)[1].value_or(0));
    scene.forward = normalize(look_at - scene.position);
    scene.right = normalize(cross(scene.forward, up));
    scene.up = cross(scene.right, scene.forward);

    const toml::array *lights = root["light"].as_array();
    if (!lights || lights->empty()) fail("expected at least one [[light]]");
    for (const auto &l : *lights) {
        const toml::table *t = l.as_table();
        if (!t) fail("light: expected a table");
        toml::node_view<const toml::node> view{t};
        if (view["kind"].value_or(std::string()) != "point") fail("light: only kind = \"point\"");
        Scene::Light light;
        light.position = vec3(view["position"], "light position");
        rgb(view["intensity"], "light intensity", light.intensity);
        scene.lights.push_back(light);
    }

    auto surface = root["surface"];
    if (surface["kind"].value_or(std::string()) != "mesh") fail("surface: only kind = \"mesh\"");
    if (surface["normals"].value_or(std::string("flat")) != "flat") fail("surface: only normals = \"flat\"");
    if (auto p = surface["path"].value<std::string>()) {
        scene.mesh = load_obj(*p);
    } else if (auto b = surface["builtin"].value<std::string>()) {
        if (*b != "bunny") fail("surface builtin: only \"bunny\"");
        scene.mesh = load_off(SSS_REPOSITORY "/harness/assets/bunny.off");
    } else {
        fail("surface: expected path or builtin");
    }
    orient_outward(scene.mesh);
    float scale = float(surface["scale"].value_or(1.0));
    V3 translate;
    if (surface["translate"]) translate = vec3(surface["translate"], "surface translate");
    for (auto &p : scene.mesh.positions) p = p * scale + translate;

    auto m = root["material"];
    rgb(m["sigma_a"], "material sigma_a", scene.sigma_a);
    rgb(m["sigma_s"], "material sigma_s", scene.sigma_s);
    float g[3] = {0, 0, 0}, eta[3] = {1, 1, 1};
    if (m["g"]) rgb(m["g"], "material g", g);
    if (m["eta"]) rgb(m["eta"], "material eta", eta);
    for (int c = 0; c < 3; c++) scene.g[c] = g[c], scene.eta[c] = eta[c];
    for (int c = 1; c < 3; c++)
        if (scene.sigma_a[c] != scene.sigma_a[0] || scene.sigma_s[c] != scene.sigma_s[0] ||
            scene.g[c] != scene.g[0] || scene.eta[c] != scene.eta[0])
            scene.grey = false;

    auto r = root["render"];
    std::string method = r["method"].value_or(std::string("hybrid"));
    std::string placement = r["placement"].value_or(std::string("paper"));
    if (method == "mc")
        scene.method = SSS_METHOD_MONTE_CARLO;
    else if (method == "hybrid")
        scene.method = placement == "nearest" ? SSS_METHOD_HYBRID_NEAREST : SSS_METHOD_HYBRID_PAPER;
    else
        fail("render method: only \"mc\" and \"hybrid\"");
    scene.spp = uint32_t(r["spp"].value_or(16));
    scene.seed = uint64_t(r["seed"].value_or(int64_t(1)));
    scene.max_events = uint32_t(r["max_events"].value_or(100000));
    scene.shadow_floor = float(r["shadow_roulette"].value_or(0.1));
    scene.exact_transport = r["transport"].value_or(std::string("exact")) == "exact";
    return scene;
}

// ------------------------------------------------------------------------------ geometry

// The filter's mode for one query.
enum class Keep { Exits, Entries, All };

struct QueryContext {
    RTCIntersectContext embree;  // first: Embree hands the filter a pointer to it
    Keep keep;
    const V3 *normals;
    V3 direction;
    // Keep::All: every crossing's (t, triangle).
    std::vector<std::pair<float, uint32_t>> *all;
};

// Ericson, Real-Time Collision Detection §5.1.5: the point of triangle abc nearest to p.
V3 closest_on_triangle(V3 p, V3 a, V3 b, V3 c) {
    V3 ab = b - a, ac = c - a, ap = p - a;
    float d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    V3 bp = p - b;
    float d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    V3 cp = p - c;
    float d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    float va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    float denom = 1.0f / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

class Geometry {
  public:
    explicit Geometry(const Mesh &mesh) : mesh_(mesh) {
        for (const auto &t : mesh.triangles) {
            V3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
            V3 n = cross(b - a, c - a);
            float l = length(n);
            normals_.push_back(l > 0 ? n / l : V3{0, 0, 1});
        }
        V3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
        for (V3 p : mesh.positions) {
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
        float diagonal = length(hi - lo);
        tolerance_ = 1e-6f * diagonal;  // the harness mesh's exit tolerance
        offset_ = 1e-5f * diagonal;     // and its offset for shadow rays and merged crossings

        device_ = rtcNewDevice(nullptr);
        if (!device_) fail("cannot create the Embree device");
        scene_ = rtcNewScene(device_);
        rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
        RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto *v = static_cast<float *>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
        for (size_t i = 0; i < mesh.positions.size(); i++) {
            v[3 * i] = mesh.positions[i].x;
            v[3 * i + 1] = mesh.positions[i].y;
            v[3 * i + 2] = mesh.positions[i].z;
        }
        auto *ix = static_cast<uint32_t *>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), mesh.triangles.size()));
        for (size_t i = 0; i < mesh.triangles.size(); i++)
            for (int k = 0; k < 3; k++) ix[3 * i + k] = mesh.triangles[i][k];
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(scene_, geometry);
        rtcReleaseGeometry(geometry);
        rtcCommitScene(scene_);
    }
    ~Geometry() {
        rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }
    Geometry(const Geometry &) = delete;
    Geometry &operator=(const Geometry &) = delete;

    size_t triangles() const { return mesh_.triangles.size(); }

    // The nearest crossing in [t_min, t_max] of the ray o + t d that `keep` accepts.
    std::optional<std::pair<float, uint32_t>> nearest(V3 o, V3 d, float t_max, Keep keep) const {
        QueryContext q;
        rtcInitIntersectContext(&q.embree);
        q.embree.filter = filter;
        q.keep = keep;
        q.normals = normals_.data();
        q.direction = d;
        q.all = nullptr;
        RTCRayHit rh;
        rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
        rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = t_max;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xffffffffu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &q.embree, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
        return std::make_pair(rh.ray.tfar, rh.hit.primID);
    }

    // Surface::intersect: the nearest crossing running out of the medium with
    // t ∈ [−tolerance, t_max], t clamped to ≥ 0.
    std::optional<Hit> intersect(V3 o, V3 d, float t_max) const {
        V3 back = o - d * tolerance_;
        auto h = nearest(back, d, t_max + tolerance_, Keep::Exits);
        if (!h) return std::nullopt;
        float t = std::max(h->first - tolerance_, 0.0f);
        if (!(t <= t_max)) t = t_max;
        return Hit{o + d * t, normals_[h->second], t};
    }

    // Geometry::hit_from_outside: the nearest crossing running into the medium.
    std::optional<Hit> hit_from_outside(V3 o, V3 d, float t_max) const {
        auto h = nearest(o, d, t_max, Keep::Entries);
        if (!h) return std::nullopt;
        return Hit{o + d * h->first, normals_[h->second], h->first};
    }

    // Geometry::occluded: any crossing between a surface point (offset along its normal)
    // and `to`.
    bool occluded(V3 from, V3 normal, V3 to) const {
        V3 start = from + normal * offset_;
        V3 d = to - start;
        float l = length(d);
        if (!(l > 0)) return false;
        d = d / l;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRay ray;
        ray.org_x = start.x, ray.org_y = start.y, ray.org_z = start.z;
        ray.dir_x = d.x, ray.dir_y = d.y, ray.dir_z = d.z;
        ray.tnear = 0.0f;
        ray.tfar = l;
        ray.time = 0.0f;
        ray.mask = 0xffffffffu;
        ray.id = 0;
        ray.flags = 0;
        rtcOccluded1(scene_, &context, &ray);
        return ray.tfar == -INFINITY;
    }

    // ProbeSurface::segment_hits: every crossing of a→b, nearest first, merging crossings
    // closer than the offset (a ray through an edge crosses both triangles), pushed into
    // the kernel's hit list.
    void segment_hits(V3 a, V3 b, SssHitList *list) const {
        V3 ab = b - a;
        float l = length(ab);
        if (!(l > 0 && std::isfinite(l))) return;
        V3 d = ab / l;
        std::vector<std::pair<float, uint32_t>> &all = scratch();
        all.clear();
        QueryContext q;
        rtcInitIntersectContext(&q.embree);
        q.embree.filter = filter;
        q.keep = Keep::All;
        q.normals = normals_.data();
        q.direction = d;
        q.all = &all;
        RTCRayHit rh;
        rh.ray.org_x = a.x, rh.ray.org_y = a.y, rh.ray.org_z = a.z;
        rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = l;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xffffffffu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &q.embree, &rh);
        std::sort(all.begin(), all.end());
        float last = -INFINITY;
        uint32_t last_triangle = UINT32_MAX;
        for (const auto &[t, triangle] : all) {
            if (triangle == last_triangle || !(t >= last + offset_)) continue;
            last = t;
            last_triangle = triangle;
            float tc = std::min(std::max(t, 0.0f), l);
            sss_hit_list_push(list, to_c(Hit{a + d * tc, normals_[triangle], tc}));
        }
    }

    // Surface::ball_is_free: no triangle within the closed ball.
    bool ball_is_free(V3 p, float radius) const {
        struct Ball {
            const Geometry *g;
            V3 p;
            float radius;
            bool free;
        } ball{this, p, radius, true};
        RTCPointQuery query;
        query.x = p.x, query.y = p.y, query.z = p.z;
        query.time = 0.0f;
        query.radius = radius;
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(scene_, &query, &context, [](RTCPointQueryFunctionArguments *args) -> bool {
            auto *b = static_cast<Ball *>(args->userPtr);
            V3 q = b->g->closest(args->primID, b->p);
            if (length(q - b->p) <= b->radius) {
                b->free = false;
                args->query->radius = 0.0f;  // nothing more to learn: end the traversal
                return true;
            }
            return false;
        }, &ball);
        return ball.free;
    }

    // Surface::closest_point: the nearest surface point, its normal, the distance.
    Hit closest_point(V3 p) const {
        struct Nearest {
            const Geometry *g;
            V3 p;
            Hit best;
        } n{this, p, Hit{p, {0, 0, 1}, INFINITY}};
        RTCPointQuery query;
        query.x = p.x, query.y = p.y, query.z = p.z;
        query.time = 0.0f;
        query.radius = INFINITY;
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(scene_, &query, &context, [](RTCPointQueryFunctionArguments *args) -> bool {
            auto *s = static_cast<Nearest *>(args->userPtr);
            V3 q = s->g->closest(args->primID, s->p);
            float d = length(q - s->p);
            if (d < s->best.distance) {
                s->best = Hit{q, s->g->normals_[args->primID], d};
                args->query->radius = d;
                return true;
            }
            return false;
        }, &n);
        return n.best;
    }

  private:
    V3 closest(uint32_t triangle, V3 p) const {
        const auto &t = mesh_.triangles[triangle];
        return closest_on_triangle(p, mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
    }

    static std::vector<std::pair<float, uint32_t>> &scratch() {
        thread_local std::vector<std::pair<float, uint32_t>> hits;
        return hits;
    }

    // The context filter: keeps a crossing by the sign of normal · direction, or records
    // every crossing and keeps none.
    static void filter(const RTCFilterFunctionNArguments *args) {
        const auto *q = reinterpret_cast<const QueryContext *>(args->context);
        for (unsigned i = 0; i < args->N; i++) {
            if (args->valid[i] != -1) continue;
            uint32_t triangle = RTCHitN_primID(args->hit, args->N, i);
            float cos = dot(q->normals[triangle], q->direction);
            bool keep = false;
            switch (q->keep) {
            case Keep::Exits: keep = cos > 0.0f; break;
            case Keep::Entries: keep = cos < 0.0f; break;
            case Keep::All: q->all->emplace_back(RTCRayN_tfar(args->ray, args->N, i), triangle); break;
            }
            if (!keep) args->valid[i] = 0;
        }
    }

    const Mesh &mesh_;
    std::vector<V3> normals_;
    float tolerance_ = 0, offset_ = 0;
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

// -------------------------------------------------------------------------- integrator

constexpr float SHADOW_SURVIVAL = 0.1f;  // the harness's ShadowRoulette::SURVIVAL
constexpr int MAX_CROSSINGS = 32;        // light through the medium
constexpr int MAX_REENTRIES = 64;        // one eye path

struct Toward {
    V3 direction;
    float distance;
};

std::optional<Toward> toward(const Scene::Light &light, V3 x) {
    V3 d = light.position - x;
    float l = length(d);
    if (!(l > 0 && std::isfinite(l))) return std::nullopt;
    return Toward{d / l, l};
}

float emission(const Scene::Light &light, V3 x, int channel) {
    V3 d = light.position - x;
    float d2 = dot(d, d);
    return d2 > 0 ? light.intensity[channel] / d2 : 0.0f;
}

float fresnel_t(float eta, float cos) {
    float f = 0;
    return sss_fresnel_transmittance(eta, cos, &f) == SSS_OK ? f : 0.0f;
}

// One channel's eye walk: everything the callbacks need.
struct Channel {
    const Scene *scene;
    const Geometry *geometry;
    SssMedium medium;
    float sigma_t, eta;
    int channel;
    bool through;   // light through the medium (exact transport at η = 1)
    float floor;    // shadow-ray roulette
    float cutoff;
    // The last exit of the current walk.
    bool exited;
    V3 exit_point, exit_direction;
    float exit_weight;
};

// The fraction of light from `light` along `t` that reaches the surface point x.
float transmission(const Channel &ch, V3 x, V3 normal, const Toward &t) {
    if (!(dot(normal, t.direction) > 0)) return 0;
    const Geometry &g = *ch.geometry;
    if (!ch.through) return g.occluded(x, normal, x + t.direction * t.distance) ? 0.0f : 1.0f;
    V3 at = x;
    float travelled = 0, inside = 0;
    for (int k = 0; k < MAX_CROSSINGS; k++) {
        auto entry = g.hit_from_outside(at, t.direction, t.distance - travelled);
        if (!entry) return std::exp(-ch.sigma_t * inside);
        travelled += entry->distance;
        float left = t.distance - travelled;
        auto exit = g.intersect(entry->point, t.direction, left);
        if (!exit) return std::exp(-ch.sigma_t * (inside + std::max(left, 0.0f)));
        inside += exit->distance;
        travelled += exit->distance;
        at = exit->point;
    }
    return 0;
}

// The straight-line connection from p inside the medium to a light (harness
// Lights::connect), with shadow-ray roulette drawing from the walk's stream.
int32_t sample_light(void *user, SssVec3 point, SssStream *stream, SssLightSample *out) {
    const Channel &ch = *static_cast<const Channel *>(user);
    const auto &lights = ch.scene->lights;
    size_t n = lights.size();
    size_t k = 0;
    float pick = 1;
    if (n > 1) {
        k = std::min(size_t(sss_unit_f32(stream) * float(n)), n - 1);
        pick = float(n);
    }
    const Scene::Light &light = lights[k];
    V3 p = from_c(point);
    auto t = toward(light, p);
    if (!t) return 0;
    const Geometry &g = *ch.geometry;
    float weight = 1;
    std::optional<Hit> exit;
    if (ch.cutoff < t->distance) {
        exit = g.intersect(p, t->direction, ch.cutoff);
        if (!exit) {
            if (!(sss_unit_f32(stream) < SHADOW_SURVIVAL)) return 0;
            weight = 1.0f / SHADOW_SURVIVAL;
            exit = g.intersect(p, t->direction, t->distance);
        }
    } else {
        exit = g.intersect(p, t->direction, t->distance);
    }
    if (!exit) return 0;
    float cos_b = dot(t->direction, exit->normal);
    if (!(cos_b > 0)) return 0;
    float f_t = fresnel_t(ch.eta, cos_b);
    if (!(f_t > 0)) return 0;
    float distance = exit->distance;
    V3 direction = -t->direction;
    if (ch.eta != 1.0f) {
        float inv = 1.0f / ch.eta;
        float cos_t = std::sqrt(std::max(1.0f - inv * inv * (1.0f - cos_b * cos_b), 0.0f));
        SssRefraction r;
        if (sss_refract_in(to_c(-t->direction), to_c(exit->normal), ch.eta, &r) != SSS_OK) return 0;
        direction = from_c(r.direction);
        distance = exit->distance * cos_b / std::max(cos_t, 1e-12f);
    }
    float attenuation = f_t * std::exp(-ch.sigma_t * distance);
    if (!(attenuation > 0)) return 0;
    if (attenuation < ch.floor) {
        float survival = attenuation / ch.floor;
        if (!(sss_unit_f32(stream) < survival)) return 0;
        weight /= survival;
    }
    Toward rest{t->direction, t->distance - exit->distance};
    float reaching = transmission(ch, exit->point, exit->normal, rest);
    if (!(reaching > 0)) return 0;
    float value = emission(light, p, ch.channel) * attenuation * weight * reaching * pick;
    if (!(value > 0 && std::isfinite(value))) return 0;
    out->direction = to_c(direction);
    out->value = value;
    return 1;
}

// E·F_t at a surface point, summed over the lights (harness Lights::irradiance).
float irradiance(void *user, SssVec3 point, SssVec3 normal) {
    const Channel &ch = *static_cast<const Channel *>(user);
    V3 x = from_c(point), n = from_c(normal);
    float total = 0;
    for (const auto &light : ch.scene->lights) {
        auto t = toward(light, x);
        if (!t) continue;
        float reaching = transmission(ch, x, n, *t);
        if (!(reaching > 0)) continue;
        float cos = dot(n, t->direction);
        total += reaching * emission(light, x, ch.channel) * cos * fresnel_t(ch.eta, cos);
    }
    return total;
}

void segment_hits(void *user, SssVec3 a, SssVec3 b, SssHitList *hits) {
    static_cast<const Channel *>(user)->geometry->segment_hits(from_c(a), from_c(b), hits);
}

int32_t surface_intersect(void *user, SssVec3 o, SssVec3 d, float t_max, SssSurfacePoint *hit) {
    auto h = static_cast<const Geometry *>(user)->intersect(from_c(o), from_c(d), t_max);
    if (!h) return 0;
    *hit = to_c(*h);
    return 1;
}

int32_t surface_ball_is_free(void *user, SssVec3 p, float radius) {
    return static_cast<const Geometry *>(user)->ball_is_free(from_c(p), radius) ? 1 : 0;
}

void surface_closest_point(void *user, SssVec3 p, SssSurfacePoint *out) {
    *out = to_c(static_cast<const Geometry *>(user)->closest_point(from_c(p)));
}

void on_exit(void *user, SssVec3 point, SssVec3 direction, float weight) {
    auto *ch = static_cast<Channel *>(user);
    ch->exited = true;
    ch->exit_point = from_c(point);
    ch->exit_direction = from_c(direction);
    ch->exit_weight = weight;
}

struct Renderer {
    const Scene &scene;
    const Geometry &geometry;
    SssMedium media[3];
    SssSurface surface;
    std::atomic<uint64_t> faults{0};

    Renderer(const Scene &s, const Geometry &g) : scene(s), geometry(g) {
        for (int c = 0; c < 3; c++) {
            SssMediumError error;
            if (sss_medium_new(s.sigma_a[c], s.sigma_s[c], s.g[c], s.eta[c], &media[c], &error) != SSS_OK) {
                char message[200];
                sss_medium_error_message(&error, message, sizeof message);
                fail(std::string("material: ") + message);
            }
        }
        std::memset(&surface, 0, sizeof surface);
        surface.size = sizeof surface;
        surface.kind = SSS_SURFACE_CALLBACKS;
        surface.user = const_cast<Geometry *>(&g);
        surface.intersect = surface_intersect;
        surface.ball_is_free = surface_ball_is_free;
        surface.closest_point = surface_closest_point;
    }

    bool eta_one() const { return scene.eta[0] == 1 && scene.eta[1] == 1 && scene.eta[2] == 1; }

    // The camera ray through image position (px, py) (harness Camera::ray, pinhole).
    V3 ray(float px, float py) const {
        float w = float(scene.width), h = float(scene.height);
        float u = 2.0f * px / w - 1.0f;
        float v = (h - 2.0f * py) / w;
        return normalize(scene.forward + scene.right * (u * scene.tan_half_fov) +
                         scene.up * (v * scene.tan_half_fov));
    }

    // One camera sample: RGB radiance.
    void sample(uint32_t column, uint32_t row, uint32_t index, double out[3]) {
        uint64_t pixels = uint64_t(scene.width) * scene.height;
        uint64_t pixel = uint64_t(row) * scene.width + column;
        SssStream stream;
        sss_stream_init(scene.seed, uint64_t(index) * pixels + pixel, &stream);
        float jx = sss_unit_f32(&stream), jy = sss_unit_f32(&stream);
        V3 d = ray(float(column) + jx, float(row) + jy);
        out[0] = out[1] = out[2] = 0;
        auto entry = geometry.hit_from_outside(scene.position, d, INFINITY);
        if (!entry) return;
        bool through = scene.exact_transport && eta_one();
        int channels = scene.grey ? 1 : 3;
        for (int c = 0; c < channels; c++) {
            SssMediumDerived derived;
            sss_medium_derived(&media[c], &derived);
            SssRefraction r;
            if (sss_refract_in(to_c(d), to_c(entry->normal), scene.eta[c], &r) != SSS_OK) continue;
            if (!(r.transmittance > 0)) continue;
            Channel ch;
            ch.scene = &scene;
            ch.geometry = &geometry;
            ch.medium = media[c];
            ch.sigma_t = derived.sigma_t;
            ch.eta = scene.eta[c];
            ch.channel = c;
            ch.through = through;
            ch.floor = scene.shadow_floor;
            ch.cutoff = INFINITY;
            if (scene.shadow_floor > 0 && ch.eta == 1.0f) {
                float s = -std::log(scene.shadow_floor) / ch.sigma_t;
                if (std::isfinite(s) && s > 0) ch.cutoff = s;
            }
            SssEyeCallbacks eye;
            std::memset(&eye, 0, sizeof eye);
            eye.size = sizeof eye;
            eye.handoff = scene.method == SSS_METHOD_MONTE_CARLO ? SSS_HANDOFF_NONE : SSS_HANDOFF_PROBE;
            eye.user = &ch;
            eye.sample_light = sample_light;
            eye.irradiance = irradiance;
            eye.segment_hits = segment_hits;
            SssTally tally;
            std::memset(&tally, 0, sizeof tally);
            tally.size = sizeof tally;
            tally.user = &ch;
            tally.on_exit = on_exit;
            SssWalkConfig config;
            sss_walk_config_default(scene.method, &config);
            SssPathStart start{to_c(*entry), r.direction, r.transmittance};
            double directional = 0, diffuse = 0;
            uint32_t events = 0;
            for (int part = 0; part < MAX_REENTRIES; part++) {
                ch.exited = false;
                config.max_events = std::max(scene.max_events > events ? scene.max_events - events : 0u, 1u);
                SssEyeSummary s;
                SssStatus status =
                    sss_eye_walk(&media[c], &surface, &config, &start, &eye, &tally, &stream, &s);
                if (status != SSS_OK && status != SSS_ERR_CALLBACK) fail("sss_eye_walk failed");
                faults += s.walk.callback_faults;
                events += s.walk.events;
                directional += s.directional;
                diffuse += s.diffuse;
                if (!(through && s.walk.outcome == SSS_OUTCOME_EXITED && events < scene.max_events) ||
                    !ch.exited)
                    break;
                auto again = geometry.hit_from_outside(ch.exit_point, ch.exit_direction, INFINITY);
                if (!again) break;
                start = SssPathStart{to_c(*again), to_c(ch.exit_direction), ch.exit_weight};
            }
            double eta = scene.eta[c];
            out[c] = directional / (eta * eta) + diffuse;
        }
        if (scene.grey) out[1] = out[2] = out[0];
    }
};

void write_pfm(const std::string &path, uint32_t w, uint32_t h, const std::vector<float> &rgb) {
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) fail("cannot write " + path);
    std::fprintf(f, "PF\n%u %u\n-1.0\n", w, h);
    for (uint32_t row = h; row-- > 0;) std::fwrite(&rgb[size_t(row) * w * 3], sizeof(float), size_t(w) * 3, f);
    if (std::fclose(f) != 0) fail("cannot write " + path);
}

[[noreturn]] void usage() {
    std::fprintf(stderr,
                 "usage: sss-embree-render SCENE.toml [--method mc|hybrid] [--spp N] [--seed S] "
                 "--out FILE.pfm [--resolution W H] [--threads T]\n");
    std::exit(2);
}

}  // namespace

int main(int argc, char **argv) {
    try {
        if (argc < 2) usage();
        std::string scene_path, out, method;
        std::optional<uint32_t> spp, width, height;
        std::optional<uint64_t> seed;
        unsigned threads = std::max(1u, std::thread::hardware_concurrency());
        for (int i = 1; i < argc; i++) {
            std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) usage();
                return argv[++i];
            };
            if (a == "--method") method = value();
            else if (a == "--spp") spp = uint32_t(std::stoul(value()));
            else if (a == "--seed") seed = std::stoull(value());
            else if (a == "--out") out = value();
            else if (a == "--threads") threads = unsigned(std::stoul(value()));
            else if (a == "--resolution") {
                width = uint32_t(std::stoul(value()));
                height = uint32_t(std::stoul(value()));
            } else if (!a.empty() && a[0] == '-') usage();
            else if (scene_path.empty()) scene_path = a;
            else usage();
        }
        if (scene_path.empty() || out.empty() || threads == 0) usage();
        if (sss_abi_version() >> 16 != SSS_ABI_VERSION >> 16 ||
            (sss_abi_version() & 0xffff) < (SSS_ABI_VERSION & 0xffff))
            fail("the sss-capi library is older than its header");
        Scene scene = load_scene(scene_path);
        if (!method.empty()) {
            if (method == "mc") scene.method = SSS_METHOD_MONTE_CARLO;
            else if (method == "hybrid") {
                if (scene.method == SSS_METHOD_MONTE_CARLO) scene.method = SSS_METHOD_HYBRID_PAPER;
            } else usage();
        }
        if (spp) scene.spp = *spp;
        if (seed) scene.seed = *seed;
        if (width) scene.width = *width, scene.height = *height;
        if (scene.width == 0 || scene.height == 0 || scene.spp == 0) fail("empty image");

        Geometry geometry(scene.mesh);
        Renderer renderer(scene, geometry);
        const uint32_t w = scene.width, h = scene.height;
        std::vector<float> image(size_t(w) * h * 3);
        std::atomic<uint32_t> next_row{0};
        auto start = std::chrono::steady_clock::now();
        auto work = [&]() {
            for (uint32_t row; (row = next_row++) < h;) {
                for (uint32_t column = 0; column < w; column++) {
                    double sum[3] = {0, 0, 0};
                    for (uint32_t k = 0; k < scene.spp; k++) {
                        double v[3];
                        renderer.sample(column, row, k, v);
                        for (int c = 0; c < 3; c++) sum[c] += v[c];
                    }
                    for (int c = 0; c < 3; c++)
                        image[(size_t(row) * w + column) * 3 + c] = float(sum[c] / scene.spp);
                }
            }
        };
        std::vector<std::thread> pool;
        for (unsigned t = 1; t < threads; t++) pool.emplace_back(work);
        work();
        for (auto &t : pool) t.join();
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        write_pfm(out, w, h, image);
        double samples = double(w) * h * scene.spp;
        std::fprintf(stderr,
                     "sss-embree-render: %s, %ux%u, %u spp, %s, %zu triangles, %u threads: %.2f s, "
                     "%.0f samples/s, %llu callback faults -> %s\n",
                     scene_path.c_str(), w, h, scene.spp,
                     scene.method == SSS_METHOD_MONTE_CARLO ? "mc" : "hybrid", geometry.triangles(), threads,
                     seconds, samples / seconds, (unsigned long long)renderer.faults.load(), out.c_str());
        return renderer.faults.load() == 0 ? 0 : 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sss-embree-render: %s\n", e.what());
        return 1;
    }
}

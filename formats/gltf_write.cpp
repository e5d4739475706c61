// SPDX-License-Identifier: MIT
// write_gltf_lods(): the progressive glTF LOD writer (gltf_write.h says what is written).
//
// References: glTF 2.0 (GLB layout, accessors), KHR_draco_mesh_compression, MSFT_lod,
// FB_ngon_encoding; GLTF-DRACO-NOTES.md for what clients and the validator expect.
//
// Stages: (1) every level becomes glTF primitives (gltf_level_mesh.h); (2) one quantization box
// for positions and one for UVs over all levels; (3) every primitive is encoded, the levels in
// parallel (TBB), with Draco (and decoded again: the accessors take their counts from the encoder,
// checked against the decoder, and POSITION's min/max from the decoded values) or as plain
// accessors; (4) the JSON is assembled with each level's buffer views contiguous, coarsest level
// first; (5) the files are written through AtomicFile and committed only when every one of them
// was written.
#include "gltf_write.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>

#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include "atomic_file.h"
#include "build_store.h"
#include "gltf_level_mesh.h"
#include "gltf_materials.h"
#include "memory_budget.h"

namespace qlod {

namespace {

using json = nlohmann::json;

constexpr int kFloat = 5126, kUShort = 5123, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Box {
    float lo[3] = {0, 0, 0};
    float range = 1;  // edge of the cube Draco quantizes in
};

struct ViewOut {
    std::vector<uint8_t> bytes;
    int target = 0;  // 0: none (Draco data)
    std::string file;  // when set: the view is `length` bytes of this file from `offset` (a streamed level)
    uint64_t offset = 0, length = 0;
    uint64_t size() const { return file.empty() ? bytes.size() : length; }
};

struct AccessorOut {
    int view = -1;  // local view index; -1 for Draco-decoded data
    int ctype = kFloat;
    size_t count = 0;
    const char* type = "SCALAR";
    json min, max;  // POSITION only
};

struct PrimOut {
    json attributes = json::object();  // semantic -> local accessor
    int indices = -1;                  // local accessor
    int draco_view = -1;               // local view of the Draco blob
    json draco_attributes = json::object();
    int material = -1;                 // global material index
};

struct LevelOut {
    std::vector<ViewOut> views;
    std::vector<AccessorOut> accessors;
    std::vector<PrimOut> prims;
    uint64_t quads = 0, polygons = 0, triangles = 0, vertices = 0, bytes = 0;
};

template <class T>
void append_pod(std::vector<uint8_t>& out, const T* data, size_t n) {
    const uint8_t* p = reinterpret_cast<const uint8_t*>(data);
    out.insert(out.end(), p, p + n * sizeof(T));
}

Status internal(const std::string& what) { return Status::error(ErrorKind::internal, what); }

// The bytes of one output file: pieces in memory and ranges of other files (streamed levels), so a
// file larger than the memory budget is written without being held whole.
struct Bytes {
    struct Piece {
        std::vector<uint8_t> mem;
        std::string file;  // set: `length` bytes of file from `offset`
        uint64_t offset = 0, length = 0;
        bool operator==(const Piece& o) const {
            return mem == o.mem && file == o.file && offset == o.offset && length == o.length;
        }
    };
    std::vector<Piece> pieces;
    uint64_t total = 0;

    uint64_t size() const { return total; }
    std::vector<uint8_t>& tail() {
        if (pieces.empty() || !pieces.back().file.empty()) pieces.emplace_back();
        return pieces.back().mem;
    }
    void append(const uint8_t* p, size_t n) {
        std::vector<uint8_t>& t = tail();
        t.insert(t.end(), p, p + n);
        total += n;
    }
    void append(const std::vector<uint8_t>& v) { append(v.data(), v.size()); }
    void append_file(const std::string& file, uint64_t offset, uint64_t length) {
        Piece pc;
        pc.file = file;
        pc.offset = offset;
        pc.length = length;
        pieces.push_back(std::move(pc));
        total += length;
    }
    void append_view(const ViewOut& v) {
        if (v.file.empty()) append(v.bytes);
        else append_file(v.file, v.offset, v.length);
    }
    void pad4(uint8_t fill = 0) {
        while (total % 4) append(&fill, 1);
    }
    bool operator==(const Bytes& o) const { return total == o.total && pieces == o.pieces; }
    bool operator!=(const Bytes& o) const { return !(*this == o); }
};

// Indices as uint16 when every index fits below the restart value 65535, else uint32.
int index_type(size_t num_vertices) { return num_vertices <= 65535 ? kUShort : kUInt; }

void bounds(const std::vector<Vec3f>& p, json& min, json& max) {
    float lo[3] = {p[0].x, p[0].y, p[0].z}, hi[3] = {p[0].x, p[0].y, p[0].z};
    for (const Vec3f& q : p) {
        const float c[3] = {q.x, q.y, q.z};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
    }
    min = {lo[0], lo[1], lo[2]};
    max = {hi[0], hi[1], hi[2]};
}

// Stage 3, plain accessors.
void encode_plain(const GltfPrimitiveMesh& p, LevelOut& L, PrimOut& po) {
    auto add_view = [&](std::vector<uint8_t>&& bytes, int target) {
        ViewOut v;
        v.bytes = std::move(bytes);
        v.target = target;
        L.views.push_back(std::move(v));
        return int(L.views.size() - 1);
    };
    auto add_accessor = [&](AccessorOut a) {
        L.accessors.push_back(std::move(a));
        return int(L.accessors.size() - 1);
    };
    const size_t nv = p.positions.size();
    std::vector<uint8_t> b;
    append_pod(b, p.positions.data(), nv);
    AccessorOut pos{add_view(std::move(b), kArrayBuffer), kFloat, nv, "VEC3", {}, {}};
    bounds(p.positions, pos.min, pos.max);
    po.attributes["POSITION"] = add_accessor(pos);
    b.clear();
    append_pod(b, p.normals.data(), nv);
    po.attributes["NORMAL"] = add_accessor({add_view(std::move(b), kArrayBuffer), kFloat, nv, "VEC3", {}, {}});
    if (!p.uvs.empty()) {
        b.clear();
        append_pod(b, p.uvs.data(), nv);
        po.attributes["TEXCOORD_0"] = add_accessor({add_view(std::move(b), kArrayBuffer), kFloat, nv, "VEC2", {}, {}});
    }
    b.clear();
    const int it = index_type(nv);
    if (it == kUShort) {
        std::vector<uint16_t> s(p.indices.begin(), p.indices.end());
        append_pod(b, s.data(), s.size());
    } else {
        append_pod(b, p.indices.data(), p.indices.size());
    }
    po.indices = add_accessor({add_view(std::move(b), kElementArrayBuffer), it, p.indices.size(), "SCALAR", {}, {}});
    L.vertices += nv;
    L.triangles += p.indices.size() / 3;
}

// Stage 3, Draco: encode, decode again, take counts and bounds.
Status encode_draco(const GltfPrimitiveMesh& p, const Box& pbox, const Box& tbox, const GltfWriteSettings& s,
                    LevelOut& L, PrimOut& po) {
    const uint32_t nv = uint32_t(p.positions.size());
    draco::Mesh mesh;
    mesh.set_num_points(nv);
    auto add = [&](draco::GeometryAttribute::Type type, int comps, const float* data) {
        draco::GeometryAttribute ga;
        ga.Init(type, nullptr, uint8_t(comps), draco::DT_FLOAT32, false, int64_t(sizeof(float)) * comps, 0);
        const int id = mesh.AddAttribute(ga, true, nv);
        draco::PointAttribute* att = mesh.attribute(id);
        for (uint32_t i = 0; i < nv; ++i) att->SetAttributeValue(draco::AttributeValueIndex(i), data + size_t(i) * comps);
        return id;
    };
    const int pid = add(draco::GeometryAttribute::POSITION, 3, &p.positions[0].x);
    const int nid = add(draco::GeometryAttribute::NORMAL, 3, &p.normals[0].x);
    const int tid = p.uvs.empty() ? -1 : add(draco::GeometryAttribute::TEX_COORD, 2, &p.uvs[0].x);
    const size_t nt = p.indices.size() / 3;
    mesh.SetNumFaces(nt);
    for (size_t t = 0; t < nt; ++t)
        mesh.SetFace(draco::FaceIndex(uint32_t(t)), {draco::PointIndex(p.indices[3 * t]), draco::PointIndex(p.indices[3 * t + 1]),
                                                     draco::PointIndex(p.indices[3 * t + 2])});

    // Shared attribute values (a position on a UV or normal seam is one value used by several points):
    // Draco then codes seams as attribute seams instead of cuts in the connectivity; 3-28% smaller
    // on models with UVs, as gltf-transform's encoder (bench/gltf_size.sh). Not with keep_quads: the
    // sequential order of points and faces is what the quads are rebuilt from.
    if (!s.keep_quads) {
        mesh.DeduplicateAttributeValues();
        mesh.DeduplicatePointIds();
    }
    draco::ExpertEncoder enc(mesh);
    enc.SetAttributeExplicitQuantization(pid, s.qp, 3, pbox.lo, pbox.range);
    enc.SetAttributeQuantization(nid, s.qn);
    if (tid >= 0) enc.SetAttributeExplicitQuantization(tid, s.qt, 2, tbox.lo, tbox.range);
    enc.SetSpeedOptions(s.encode_speed, s.decode_speed);
    enc.SetEncodingMethod(s.keep_quads ? draco::MESH_SEQUENTIAL_ENCODING : draco::MESH_EDGEBREAKER_ENCODING);
    enc.SetTrackEncodedProperties(true);
    draco::EncoderBuffer buffer;
    const draco::Status st = enc.EncodeToBuffer(&buffer);
    if (!st.ok()) return internal("Draco encoder: " + st.error_msg_string());
    const size_t points = enc.num_encoded_points(), faces = enc.num_encoded_faces();

    draco::DecoderBuffer in;
    in.Init(buffer.data(), buffer.size());
    draco::Decoder dec;
    auto decoded = dec.DecodeMeshFromBuffer(&in);
    if (!decoded.ok()) return internal("Draco cannot decode its own output: " + decoded.status().error_msg_string());
    const draco::Mesh& dm = *decoded.value();
    if (dm.num_points() != points || dm.num_faces() != faces)
        return internal("Draco encoder reports " + std::to_string(points) + " points and " + std::to_string(faces) +
                        " faces, the decoder finds " + std::to_string(dm.num_points()) + " and " +
                        std::to_string(dm.num_faces()));
    const draco::PointAttribute* dpos = dm.GetAttributeByUniqueId(mesh.attribute(pid)->unique_id());
    if (!dpos || points == 0) return internal("Draco output has no positions");
    std::vector<Vec3f> decoded_pos(points);
    for (uint32_t i = 0; i < points; ++i)
        dpos->ConvertValue<float>(dpos->mapped_index(draco::PointIndex(i)), 3, &decoded_pos[i].x);

    std::vector<uint8_t> blob(buffer.data(), buffer.data() + buffer.size());
    ViewOut view;
    view.bytes = std::move(blob);
    L.views.push_back(std::move(view));
    po.draco_view = int(L.views.size() - 1);
    auto add_accessor = [&](AccessorOut a) {
        L.accessors.push_back(std::move(a));
        return int(L.accessors.size() - 1);
    };
    AccessorOut pos{-1, kFloat, points, "VEC3", {}, {}};
    bounds(decoded_pos, pos.min, pos.max);
    po.attributes["POSITION"] = add_accessor(pos);
    po.attributes["NORMAL"] = add_accessor({-1, kFloat, points, "VEC3", {}, {}});
    po.draco_attributes["POSITION"] = mesh.attribute(pid)->unique_id();
    po.draco_attributes["NORMAL"] = mesh.attribute(nid)->unique_id();
    if (tid >= 0) {
        po.attributes["TEXCOORD_0"] = add_accessor({-1, kFloat, points, "VEC2", {}, {}});
        po.draco_attributes["TEXCOORD_0"] = mesh.attribute(tid)->unique_id();
    }
    po.indices = add_accessor({-1, index_type(points), faces * 3, "SCALAR", {}, {}});
    L.vertices += points;
    L.triangles += faces;
    return Status::ok();
}

// Stage 3, a streamed level in Draco chunks (gltf_write.h): its plain data mapped read-only; each chunk
// of Q quads (2Q triangles in storage order) takes the vertices it uses, renumbered in the order of
// their ids, and is encoded by encode_draco(); a pipeline of kStreamedChunksInFlight tokens bounds the
// chunks in memory and appends their blobs to draco_file in chunk order, so the bytes do not depend on
// the thread count. Shared positions get the same quantized values in every chunk (one box), so the
// chunks do not crack apart and a reader that welds bit-identical positions (gltf.h) gets one surface.
Status encode_streamed_draco(const GltfStreamedLevel& sl, const Box& pbox, const Box& tbox, const GltfWriteSettings& s,
                             int material, LevelOut& L) {
    if (sl.draco_file.empty()) return internal(sl.file + ": a streamed level has no file for its Draco chunks");
    const int fd = ::open(sl.file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::io(sl.file + ": cannot open: " + std::strerror(errno));
    const uint64_t isize = sl.index_type == kUShort ? 2 : 4;
    const uint64_t length = sl.index_offset + 3 * sl.triangles * isize;
    void* map = ::mmap(nullptr, size_t(length), PROT_READ, MAP_SHARED, fd, 0);
    ::close(fd);
    if (map == MAP_FAILED) return Status::io(sl.file + ": cannot map: " + std::strerror(errno));
    const uint8_t* base = static_cast<const uint8_t*>(map);
    auto index = [&](uint64_t i) -> uint32_t {
        const uint8_t* q = base + sl.index_offset + i * isize;
        if (isize == 2) {
            uint16_t v;
            std::memcpy(&v, q, 2);
            return v;
        }
        uint32_t v;
        std::memcpy(&v, q, 4);
        return v;
    };
    auto vec = [&](uint64_t offset, uint32_t v) {
        Vec3f p;
        std::memcpy(&p, base + offset + 12 * uint64_t(v), 12);
        return p;
    };
    const int out_fd = ::open(sl.draco_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (out_fd < 0) {
        ::munmap(map, size_t(length));
        return Status::io(sl.draco_file + ": cannot create: " + std::strerror(errno));
    }
    const uint64_t q = s.streamed_chunk_quads, chunks = (sl.quads + q - 1) / q;
    struct Chunk {
        uint64_t number = 0;
        LevelOut part;
        PrimOut po;
        Status st;
    };
    uint64_t next = 0, written = 0;
    Status result;
    tbb::parallel_pipeline(
        kStreamedChunksInFlight,
        tbb::make_filter<void, std::shared_ptr<Chunk>>(tbb::filter_mode::serial_in_order,
                                                       [&](tbb::flow_control& fc) -> std::shared_ptr<Chunk> {
                                                           if (next == chunks) {
                                                               fc.stop();
                                                               return nullptr;
                                                           }
                                                           auto c = std::make_shared<Chunk>();
                                                           c->number = next++;
                                                           return c;
                                                       }) &
            tbb::make_filter<std::shared_ptr<Chunk>, std::shared_ptr<Chunk>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Chunk> c) {
                    const uint64_t t0 = 2 * q * c->number, t1 = std::min<uint64_t>(sl.triangles, t0 + 2 * q);
                    GltfPrimitiveMesh pm;
                    pm.indices.resize(size_t(3 * (t1 - t0)));
                    for (uint64_t i = 0; i < pm.indices.size(); ++i) pm.indices[i] = index(3 * t0 + i);
                    std::vector<uint32_t> ids(pm.indices);
                    std::sort(ids.begin(), ids.end());
                    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
                    for (uint32_t& i : pm.indices)
                        i = uint32_t(std::lower_bound(ids.begin(), ids.end(), i) - ids.begin());
                    pm.positions.resize(ids.size());
                    pm.normals.resize(ids.size());
                    for (size_t k = 0; k < ids.size(); ++k) {
                        pm.positions[k] = vec(sl.position_offset, ids[k]);
                        pm.normals[k] = vec(sl.normal_offset, ids[k]);
                    }
                    c->st = encode_draco(pm, pbox, tbox, s, c->part, c->po);
                    return c;
                }) &
            tbb::make_filter<std::shared_ptr<Chunk>, void>(tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Chunk> c) {
                if (!result) return;
                if (!c->st) {
                    result = c->st;
                    return;
                }
                const std::vector<uint8_t>& blob = c->part.views[size_t(c->po.draco_view)].bytes;
                size_t at = 0;
                while (at < blob.size()) {
                    const ssize_t w = ::write(out_fd, blob.data() + at, blob.size() - at);
                    if (w < 0 && errno == EINTR) continue;
                    if (w <= 0) {
                        result = Status::io(sl.draco_file + ": cannot write: " + std::strerror(w < 0 ? errno : EIO));
                        return;
                    }
                    at += size_t(w);
                }
                ViewOut v;
                v.file = sl.draco_file;
                v.offset = written;
                v.length = blob.size();
                written += blob.size();
                const int view = int(L.views.size());
                L.views.push_back(std::move(v));
                const int acc = int(L.accessors.size());
                for (AccessorOut& a : c->part.accessors) L.accessors.push_back(std::move(a));
                PrimOut po = std::move(c->po);
                for (auto it = po.attributes.begin(); it != po.attributes.end(); ++it) it.value() = acc + it.value().get<int>();
                po.indices += acc;
                po.draco_view = view;
                po.material = material;
                L.prims.push_back(std::move(po));
                L.vertices += c->part.vertices;
                L.triangles += c->part.triangles;
            }));
    ::munmap(map, size_t(length));
    if (::close(out_fd) != 0 && result) result = Status::io(sl.draco_file + ": cannot write: " + std::strerror(errno));
    return result;
}

// A cube around all given points (Draco quantizes in a cube of edge `range` from `lo`).
template <class P, int N>
Box make_box(const std::vector<const std::vector<P>*>& sets) {
    Box b;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const auto* s : sets)
        for (const P& p : *s) {
            const float* c = &p.x;
            for (int k = 0; k < N; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
        }
    float range = 0;
    for (int k = 0; k < N; ++k) {
        if (!(lo[k] <= hi[k])) lo[k] = hi[k] = 0;
        b.lo[k] = lo[k];
        range = std::max(range, hi[k] - lo[k]);
    }
    b.range = range > 0 ? range : 1.0f;
    return b;
}

struct FileOut {
    std::string path;
    Bytes bytes;
};

Bytes bytes_of(const std::vector<uint8_t>& v) {
    Bytes b;
    b.append(v);
    return b;
}

std::string stem_of(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of('/');
    return dot == std::string::npos || (slash != std::string::npos && dot < slash) ? path : path.substr(0, dot);
}

std::string base_name(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string lower_ext(const std::string& path) {
    const std::string stem = stem_of(path);
    std::string e = path.substr(stem.size());
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

std::string image_file_ext(const std::string& mime) {
    if (mime == "image/png") return ".png";
    if (mime == "image/jpeg") return ".jpg";
    if (mime == "image/webp") return ".webp";
    if (mime == "image/ktx2") return ".ktx2";
    return ".bin";
}

// What one asset file holds: which levels (finest first, by their global numbers) and whether
// they form an MSFT_lod chain.
struct AssetPlan {
    std::string path;
    std::string image_stem;  // a .gltf's side files: <image_stem>_lod<k>.bin, <image_stem>_image<k>.<ext>, shared by all
    bool glb = true;
    std::vector<int> levels;
    bool lod = true;
};

// Stage 4: JSON and binary files of one asset.
Status assemble(const AssetPlan& plan, const std::vector<LevelOut>& out, const std::vector<LodLevelOut>& in,
                const std::vector<double>& coverage, const GltfMaterialDefs& mats, const json& asset_extras,
                const GltfWriteSettings& s, std::vector<FileOut>& files) {
    const size_t n = plan.levels.size();
    const std::string stem = stem_of(plan.path);
    json doc;
    doc["asset"] = {{"version", "2.0"}, {"generator", s.generator}, {"extras", {{"qlod", asset_extras}}}};
    json buffers = json::array(), views = json::array(), accessors = json::array(), meshes = json::array(),
         nodes = json::array();

    // Buffers and views: GLB one buffer with the levels coarsest first; .gltf one buffer per level.
    std::vector<std::vector<int>> view_index(n);
    std::vector<std::pair<uint64_t, uint64_t>> ranges(n);
    Bytes bin;
    std::vector<Bytes> level_bins(plan.glb ? 0 : n);
    for (size_t r = n; r-- > 0;) {
        const LevelOut& L = out[size_t(plan.levels[r])];
        Bytes& dst = plan.glb ? bin : level_bins[r];
        const int buffer = plan.glb ? 0 : int(r);
        dst.pad4();
        const uint64_t begin = dst.size();
        for (const ViewOut& v : L.views) {
            dst.pad4();
            json jv = {{"buffer", buffer}, {"byteOffset", dst.size()}, {"byteLength", v.size()}};
            if (v.target) jv["target"] = v.target;
            dst.append_view(v);
            views.push_back(jv);
            view_index[r].push_back(int(views.size() - 1));
        }
        ranges[r] = {begin, dst.size() - begin};
    }

    // Images: after the levels in the BIN chunk of a GLB; own files next to a .gltf.
    json images = mats.images;
    for (json& im : images) {
        if (!im.contains("qlod_bytes")) continue;
        const size_t k = im["qlod_bytes"].get<size_t>();
        im.erase("qlod_bytes");
        const std::vector<uint8_t>& bytes = mats.image_bytes[k];
        if (plan.glb) {
            bin.pad4();
            views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}});
            bin.append(bytes);
            im["bufferView"] = views.size() - 1;
        } else {
            const std::string name = plan.image_stem + "_image" + std::to_string(k) + image_file_ext(im.value("mimeType", ""));
            if (std::none_of(files.begin(), files.end(), [&](const FileOut& f) { return f.path == name; }))
                files.push_back({name, bytes_of(bytes)});
            im["uri"] = base_name(name);
            im.erase("mimeType");
        }
    }
    if (plan.glb) {
        bin.pad4();
        buffers.push_back({{"byteLength", bin.size()}});
    } else {
        // A level's .bin does not depend on the asset that refers to it: split files share the main's.
        for (size_t r = 0; r < n; ++r) {
            level_bins[r].pad4();
            const std::string name = plan.image_stem + "_lod" + std::to_string(plan.levels[r]) + ".bin";
            buffers.push_back({{"byteLength", level_bins[r].size()}, {"uri", base_name(name)}});
            auto same = std::find_if(files.begin(), files.end(), [&](const FileOut& f) { return f.path == name; });
            if (same == files.end()) files.push_back({name, std::move(level_bins[r])});
            else if (same->bytes != level_bins[r]) return internal(name + ": two assets disagree on the level's bytes");
        }
    }

    // Accessors, meshes and nodes, finest first.
    for (size_t r = 0; r < n; ++r) {
        const int level = plan.levels[r];
        const LevelOut& L = out[size_t(level)];
        const size_t acc_base = accessors.size();
        for (const AccessorOut& a : L.accessors) {
            json ja = {{"componentType", a.ctype}, {"count", a.count}, {"type", a.type}};
            if (a.view >= 0) ja["bufferView"] = view_index[r][size_t(a.view)];
            if (!a.min.is_null()) ja["min"] = a.min, ja["max"] = a.max;
            accessors.push_back(ja);
        }
        json prims = json::array();
        for (const PrimOut& p : L.prims) {
            json jp;
            json attrs = json::object();
            for (auto it = p.attributes.begin(); it != p.attributes.end(); ++it)
                attrs[it.key()] = acc_base + it.value().get<size_t>();
            jp["attributes"] = attrs;
            jp["indices"] = acc_base + size_t(p.indices);
            if (p.material >= 0) jp["material"] = p.material;
            json ext = json::object();
            if (p.draco_view >= 0)
                ext["KHR_draco_mesh_compression"] = {{"bufferView", view_index[r][size_t(p.draco_view)]},
                                                     {"attributes", p.draco_attributes}};
            if (s.keep_quads) ext["FB_ngon_encoding"] = json::object();
            if (!ext.empty()) jp["extensions"] = ext;
            prims.push_back(jp);
        }
        const std::string name = "LOD" + std::to_string(level);
        meshes.push_back({{"name", name}, {"primitives", prims}});
        json info = {{"level", level},
                     {"error_abs", in[size_t(level)].error_abs},
                     {"error_rel", in[size_t(level)].error_rel},
                     {"quads", L.quads},
                     {"polygons", L.polygons},
                     {"triangles", L.triangles},
                     {"vertices", L.vertices},
                     {"bytes", L.bytes}};
        if (plan.glb) info["bin_range"] = {ranges[r].first, ranges[r].second};
        if (!in[size_t(level)].stats.is_null()) info["stats"] = in[size_t(level)].stats;
        if (in[size_t(level)].error_source) info["error_source"] = in[size_t(level)].error_source;
        json node = {{"name", name}, {"mesh", r}, {"extras", {{"qlod", info}}}};
        nodes.push_back(node);
    }
    if (plan.lod && n > 1) {
        json ids = json::array();
        for (size_t r = 1; r < n; ++r) ids.push_back(r);
        nodes[0]["extensions"] = {{"MSFT_lod", {{"ids", ids}}}};
        nodes[0]["extras"]["MSFT_screencoverage"] = coverage;
    }

    std::vector<std::string> used = mats.extensions_used, required = mats.extensions_required;
    if (s.draco) used.push_back("KHR_draco_mesh_compression"), required.push_back("KHR_draco_mesh_compression");
    if (plan.lod && n > 1) used.push_back("MSFT_lod");
    if (s.keep_quads) used.push_back("FB_ngon_encoding");
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    std::sort(required.begin(), required.end());
    required.erase(std::unique(required.begin(), required.end()), required.end());
    if (!used.empty()) doc["extensionsUsed"] = used;
    if (!required.empty()) doc["extensionsRequired"] = required;
    doc["scene"] = 0;
    doc["scenes"] = json::array({{{"nodes", {0}}}});
    doc["nodes"] = nodes;
    doc["meshes"] = meshes;
    if (!mats.materials.empty()) doc["materials"] = mats.materials;
    if (!mats.textures.empty()) doc["textures"] = mats.textures;
    if (!mats.samplers.empty()) doc["samplers"] = mats.samplers;
    if (!images.empty()) doc["images"] = images;
    doc["accessors"] = accessors;
    doc["bufferViews"] = views;
    doc["buffers"] = buffers;

    std::string text = doc.dump();
    if (!plan.glb) {
        text += '\n';
        files.push_back({plan.path, bytes_of(std::vector<uint8_t>(text.begin(), text.end()))});
        return Status::ok();
    }
    while (text.size() % 4) text += ' ';
    const uint64_t total = 12 + 8 + text.size() + 8 + bin.size();
    if (total > 0xffffffffu) return Status::error(ErrorKind::usage, plan.path + ": a GLB cannot exceed 4 GiB; write .gltf");
    Bytes glb;
    auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const uint8_t*>(&v), sizeof v); };
    u32(0x46546C67), u32(2), u32(uint32_t(total));
    u32(uint32_t(text.size())), u32(0x4E4F534A);
    glb.append(reinterpret_cast<const uint8_t*>(text.data()), text.size());
    u32(uint32_t(bin.size())), u32(0x004E4942);
    for (Bytes::Piece& pc : bin.pieces) {
        if (pc.file.empty()) glb.append(pc.mem);
        else glb.append_file(pc.file, pc.offset, pc.length);
    }
    files.push_back({plan.path, std::move(glb)});
    return Status::ok();
}

// Copies `length` bytes of `file` from `offset` into out, 1 MiB at a time; the pages read are dropped
// from the page cache behind the copy (a streamed level is read once; under a memory cap they would
// crowd out the pages still needed).
Status copy_range(const std::string& file, uint64_t offset, uint64_t length, AtomicFile& out) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::io(file + ": cannot open: " + std::strerror(errno));
    std::vector<uint8_t> buf(size_t(1) << 20);
    uint64_t at = offset, left = length;
    while (left > 0) {
        const size_t want = size_t(std::min<uint64_t>(left, buf.size()));
        const ssize_t got = ::pread(fd, buf.data(), want, off_t(at));
        if (got <= 0) {
            const int err = got < 0 ? errno : EIO;
            ::close(fd);
            return Status::io(file + ": cannot read: " + std::strerror(err));
        }
        out.write(buf.data(), size_t(got));
        ::posix_fadvise(fd, off_t(at), off_t(got), POSIX_FADV_DONTNEED);
        at += uint64_t(got);
        left -= uint64_t(got);
    }
    ::close(fd);
    return Status::ok();
}

// Stage 5: all files to temporaries, then renamed into place (the main file last).
Status write_files(const std::vector<FileOut>& files) {
    std::vector<std::unique_ptr<AtomicFile>> open;
    for (const FileOut& f : files) {
        open.push_back(std::make_unique<AtomicFile>());
        if (Status st = open.back()->open(f.path); !st) return st;
        for (const Bytes::Piece& pc : f.bytes.pieces) {
            if (pc.file.empty()) open.back()->write(pc.mem.data(), pc.mem.size());
            else if (Status st = copy_range(pc.file, pc.offset, pc.length, *open.back()); !st) return st;
        }
    }
    for (auto& f : open)
        if (Status st = f->commit(); !st) return st;
    return Status::ok();
}

}  // namespace

uint32_t chunk_quads_for_budget(uint64_t budget) {
    const uint64_t share = budget > kProcessBytes ? (budget - kProcessBytes) / 2 : budget / 4;
    return uint32_t(std::clamp<uint64_t>(share / (kStreamedChunksInFlight * kChunkEncodeBytesPerQuad), 1024,
                                         kMaxChunkQuads));
}

std::vector<double> screen_coverage(const std::vector<double>& e, double pixel_error, double screen_pixels) {
    std::vector<double> v(e.size(), 0.0);
    for (size_t i = 0; i + 1 < e.size(); ++i) {
        const double next = e[i + 1] * screen_pixels;
        v[i] = next > 0 ? std::min(1.0, pixel_error / next) : 1.0;
        if (i > 0) v[i] = std::min(v[i], v[i - 1]);
    }
    return v;
}

Status write_gltf_lods(const std::string& path, const std::vector<LodLevelOut>& levels, const GltfWriteSettings& s,
                       GltfWriteResult* result) {
    auto usage = [&](const std::string& what) { return Status::error(ErrorKind::usage, path + ": " + what); };
    const std::string ext = lower_ext(path);
    if (ext != ".glb" && ext != ".gltf") return usage("the output must end in .glb or .gltf");
    if (levels.empty()) return usage("no levels to write");
    for (int q : {s.qp, s.qn, s.qt})
        if (q < 1 || q > 30) return usage("quantization bits must be 1..30, not " + std::to_string(q));
    if (s.encode_speed < 0 || s.encode_speed > 10 || s.decode_speed < 0 || s.decode_speed > 10)
        return usage("Draco speeds must be 0..10");
    if (!(s.pixel_error > 0) || !(s.screen_pixels > 0)) return usage("pixel_error and screen_pixels must be positive");

    // Stage 1: primitives per level; material names merged over the levels.
    std::vector<std::vector<GltfPrimitiveMesh>> prims(levels.size());
    std::vector<std::string> names;
    std::vector<std::vector<int>> material_map(levels.size());
    bool any_unnamed = false;
    std::string material_library;
    std::vector<uint64_t> quads(levels.size(), 0), polygons(levels.size(), 0);
    for (size_t l = 0; l < levels.size(); ++l) {
        const LodLevelOut& lv = levels[l];
        if (int(lv.soup != nullptr) + int(lv.store != nullptr) + int(lv.streamed != nullptr) != 1)
            return usage("level " + std::to_string(l) + " must have exactly one of soup, store and streamed");
        if (lv.streamed) {  // written already: one primitive with the default material
            if (lv.streamed->triangles == 0) return usage("level " + std::to_string(l) + " has no faces");
            any_unnamed = true;
            quads[l] = polygons[l] = lv.streamed->quads;
            continue;
        }
        PolygonSoup converted;
        if (lv.store) store_to_soup(*lv.store, converted);
        const PolygonSoup& soup = lv.store ? converted : *lv.soup;
        if (l == 0) material_library = soup.material_library;
        if (soup.num_faces() == 0) return usage("level " + std::to_string(l) + " has no faces");
        LevelMeshSettings ms;
        ms.keep_quads = s.keep_quads;
        if (Status st = build_level_mesh(soup, ms, prims[l]); !st) return usage("level " + std::to_string(l) + ": " + st.message());
        for (const std::string& m : soup.materials) {
            auto it = std::find(names.begin(), names.end(), m);
            material_map[l].push_back(int(it - names.begin()));
            if (it == names.end()) names.push_back(m);
        }
        for (const GltfPrimitiveMesh& p : prims[l]) {
            any_unnamed |= p.material < 0;
            quads[l] += p.quads;
            polygons[l] += p.polygons;
        }
    }
    // Primitives without a material get a plain default one (see gltf_materials.h).
    int default_material = -1;
    if (any_unnamed) {
        std::string d = "default";
        while (std::find(names.begin(), names.end(), d) != names.end()) d += "_";
        default_material = int(names.size());
        names.push_back(d);
    }
    GltfMaterialDefs mats;
    if (Status st = gltf_material_definitions(names, s.material_source, material_library, path, mats); !st) return st;

    // Stage 2: shared quantization boxes.
    std::vector<const std::vector<Vec3f>*> pos_sets;
    std::vector<const std::vector<Vec2f>*> uv_sets;
    for (const auto& lp : prims)
        for (const GltfPrimitiveMesh& p : lp) {
            pos_sets.push_back(&p.positions);
            if (!p.uvs.empty()) uv_sets.push_back(&p.uvs);
        }
    std::vector<std::vector<Vec3f>> streamed_bounds;  // a streamed level's box as two points
    for (const LodLevelOut& lv : levels)
        if (lv.streamed)
            streamed_bounds.push_back({{lv.streamed->lo[0], lv.streamed->lo[1], lv.streamed->lo[2]},
                                       {lv.streamed->hi[0], lv.streamed->hi[1], lv.streamed->hi[2]}});
    for (const auto& b : streamed_bounds) pos_sets.push_back(&b);
    const Box pbox = make_box<Vec3f, 3>(pos_sets), tbox = make_box<Vec2f, 2>(uv_sets);

    // Stage 3: encode, one task per level (TBB; each writes only its own LevelOut, so the bytes do not depend
    // on the thread count). Progress counts finished levels.
    std::vector<LevelOut> out(levels.size());
    std::vector<Status> level_status(levels.size());
    std::mutex progress_mutex;
    size_t levels_done = 0;
    auto encode_level = [&](size_t l) -> Status {
        LevelOut& L = out[l];
        L.quads = quads[l];
        L.polygons = polygons[l];
        if (const GltfStreamedLevel* sl = levels[l].streamed; sl && s.draco && s.streamed_chunk_quads > 0) {
            if (Status st = encode_streamed_draco(*sl, pbox, tbox, s, default_material, L); !st)
                return Status::error(st.kind(), path + ": level " + std::to_string(l) + ": " + st.message());
            return Status::ok();
        }
        if (const GltfStreamedLevel* sl = levels[l].streamed) {
            const uint64_t nv = sl->vertices, isize = sl->index_type == kUShort ? 2 : 4;
            auto file_view = [&](uint64_t offset, uint64_t length, int target) {
                ViewOut v;
                v.target = target;
                v.file = sl->file;
                v.offset = offset;
                v.length = length;
                L.views.push_back(std::move(v));
                return int(L.views.size() - 1);
            };
            PrimOut po;
            po.material = default_material;
            AccessorOut pos{file_view(sl->position_offset, nv * 12, kArrayBuffer), kFloat, size_t(nv), "VEC3", {}, {}};
            pos.min = {sl->lo[0], sl->lo[1], sl->lo[2]};
            pos.max = {sl->hi[0], sl->hi[1], sl->hi[2]};
            L.accessors.push_back(pos);
            po.attributes["POSITION"] = int(L.accessors.size() - 1);
            L.accessors.push_back({file_view(sl->normal_offset, nv * 12, kArrayBuffer), kFloat, size_t(nv), "VEC3", {}, {}});
            po.attributes["NORMAL"] = int(L.accessors.size() - 1);
            L.accessors.push_back({file_view(sl->index_offset, 3 * sl->triangles * isize, kElementArrayBuffer),
                                   sl->index_type, size_t(3 * sl->triangles), "SCALAR", {}, {}});
            po.indices = int(L.accessors.size() - 1);
            L.prims.push_back(std::move(po));
            L.vertices = nv;
            L.triangles = sl->triangles;
            return Status::ok();
        }
        for (const GltfPrimitiveMesh& p : prims[l]) {
            if (p.indices.empty()) continue;
            PrimOut po;
            po.material = p.material < 0 ? default_material : material_map[l][size_t(p.material)];
            if (s.draco) {
                if (Status st = encode_draco(p, pbox, tbox, s, L, po); !st)
                    return Status::error(st.kind(), path + ": level " + std::to_string(l) + ": " + st.message());
            } else {
                encode_plain(p, L, po);
            }
            L.prims.push_back(std::move(po));
        }
        if (L.prims.empty()) return usage("level " + std::to_string(l) + " has no triangles");
        prims[l].clear();
        prims[l].shrink_to_fit();
        return Status::ok();
    };
    tbb::parallel_for(size_t(0), levels.size(), [&](size_t l) {
        level_status[l] = encode_level(l);
        if (level_status[l])
            for (const ViewOut& v : out[l].views) out[l].bytes += v.size();
        if (!s.progress) return;
        std::lock_guard<std::mutex> lock(progress_mutex);
        s.progress(++levels_done, levels.size());
    });
    for (const Status& st : level_status)
        if (!st) return st;

    std::vector<double> errors;
    for (const LodLevelOut& lv : levels) errors.push_back(lv.error_rel);
    const std::vector<double> coverage = screen_coverage(errors, s.pixel_error, s.screen_pixels);
    json asset_extras = {{"levels", levels.size()},
                         {"screencoverage", {{"pixel_error", s.pixel_error}, {"screen_pixels", s.screen_pixels},
                                             {"rule", "value_i = min(1, pixel_error / (error_rel_{i+1} * screen_pixels)), "
                                                      "non-increasing, last 0; coverage = bounding-box diagonal / screen height"}}}};
    if (s.draco)
        asset_extras["quantization"] = {{"qp", s.qp}, {"qn", s.qn}, {"qt", s.qt},
                                        {"position_origin", {pbox.lo[0], pbox.lo[1], pbox.lo[2]}},
                                        {"position_range", pbox.range},
                                        {"position_step", pbox.range / float((1u << s.qp) - 1)}};

    // Stage 4 and 5.
    std::vector<FileOut> files;
    AssetPlan main_plan{path, stem_of(path), ext == ".glb", {}, true};
    for (size_t l = 0; l < levels.size(); ++l) main_plan.levels.push_back(int(l));
    if (Status st = assemble(main_plan, out, levels, coverage, mats, asset_extras, s, files); !st) return st;
    if (s.split)
        for (size_t l = 0; l < levels.size(); ++l) {
            AssetPlan one{stem_of(path) + "_lod" + std::to_string(l) + ext, stem_of(path), ext == ".glb", {int(l)}, false};
            if (Status st = assemble(one, out, levels, coverage, mats, asset_extras, s, files); !st) return st;
        }
    // The main file last: a reader never sees it before the files it refers to.
    std::stable_partition(files.begin(), files.end(), [&](const FileOut& f) { return f.path != path; });
    if (Status st = write_files(files); !st) return st;
    if (result) {
        result->level_bytes.clear();
        for (const LevelOut& L : out) result->level_bytes.push_back(L.bytes);
        result->file_bytes = 0;
        for (const FileOut& f : files)
            if (f.path == path) result->file_bytes = f.bytes.size();
    }
    spdlog::debug("{}: wrote {} levels in {} files", path, levels.size(), files.size());
    return Status::ok();
}

}  // namespace qlod

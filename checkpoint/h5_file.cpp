#include "checkpoint/h5_file.hpp"

#include "base/error.hpp"
#include "checkpoint/mpi_agree.hpp"

#include <hdf5.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <type_traits>
#include <utility>

static_assert(std::is_same_v<hid_t, std::int64_t>, "h5_file.hpp stores hid_t as std::int64_t");

namespace pyrobed::checkpoint {
namespace {

namespace fs = std::filesystem;

/// Target size of one chunk: large enough for efficient I/O, small enough that a checksum
/// failure pins the damage to a few thousand rows and verify() spreads chunks over ranks.
constexpr std::size_t chunk_bytes = std::size_t{1} << 20;

void quiet_hdf5() {
    H5open();
    // No automatic printing of the HDF5 error stack: errors become CheckpointError messages.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* e, void* data) {
    auto* out = static_cast<std::vector<std::string>*>(data);
    std::string entry = e->func_name ? e->func_name : "?";
    entry += ": ";
    entry += e->desc ? e->desc : "";
    out->push_back(std::move(entry));
    return 0;
}

/// The innermost entries of the HDF5 error stack (where the error was detected, with errno
/// texts such as "File too large"), then clears it.
std::string hdf5_errors() {
    std::vector<std::string> entries;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &entries);
    H5Eclear2(H5E_DEFAULT);
    if (entries.empty()) return "no HDF5 error message";
    if (std::getenv("PYROBED_H5_DEBUG")) {
        for (const auto& e : entries) std::fprintf(stderr, "  hdf5: %s\n", e.c_str());
    }
    const std::size_t keep = 3;
    const std::size_t from = entries.size() > keep ? entries.size() - keep : 0;
    std::string out;
    for (std::size_t i = from; i < entries.size(); ++i) {
        if (!out.empty()) out += "; ";
        out += entries[i];
    }
    // MPI-IO messages carry multi-line error stacks; keep the message on one line.
    std::replace(out.begin(), out.end(), '\n', ' ');
    return out;
}

/// An HDF5 identifier closed at scope exit.
class Hid {
public:
    using Closer = herr_t (*)(hid_t);
    Hid() = default;
    Hid(hid_t id, Closer closer)
        : m_id(id)
        , m_closer(closer) {}
    Hid(Hid&& o) noexcept
        : m_id(std::exchange(o.m_id, -1))
        , m_closer(o.m_closer) {}
    Hid& operator=(Hid&& o) noexcept {
        std::swap(m_id, o.m_id);
        std::swap(m_closer, o.m_closer);
        return *this;
    }
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;
    ~Hid() {
        if (m_id >= 0 && m_closer) m_closer(m_id);
    }
    hid_t get() const { return m_id; }

private:
    hid_t m_id = -1;
    Closer m_closer = nullptr;
};

[[noreturn]] void throw_hdf5(const std::string& context, const char* call) {
    throw CheckpointError(context + ": " + call + " failed: " + hdf5_errors());
}

Hid checked(hid_t id, Hid::Closer closer, const std::string& context, const char* call) {
    if (id < 0) throw_hdf5(context, call);
    return Hid(id, closer);
}

void checked(herr_t rc, const std::string& context, const char* call) {
    if (rc < 0) throw_hdf5(context, call);
}

std::string file_context(const std::string& path) {
    return "checkpoint '" + path + "'";
}

std::string dataset_context(const std::string& path, std::string_view name) {
    return file_context(path) + ", dataset '" + std::string(name) + "'";
}

std::string attribute_context(const std::string& path, std::string_view object,
                              std::string_view name) {
    return file_context(path) + ", attribute '" + std::string(name) + "' of '" +
           std::string(object) + "'";
}

hid_t native_type(ScalarType t) {
    switch (t) {
    case ScalarType::f64:
        return H5T_NATIVE_DOUBLE;
    case ScalarType::i32:
        return H5T_NATIVE_INT32;
    case ScalarType::i64:
        return H5T_NATIVE_INT64;
    case ScalarType::u64:
        return H5T_NATIVE_UINT64;
    case ScalarType::u8:
        return H5T_NATIVE_UINT8;
    case ScalarType::chr:
        return H5T_NATIVE_CHAR;
    }
    return -1;
}

std::size_t size_of(ScalarType t) {
    switch (t) {
    case ScalarType::f64:
    case ScalarType::i64:
    case ScalarType::u64:
        return 8;
    case ScalarType::i32:
        return 4;
    case ScalarType::u8:
    case ScalarType::chr:
        return 1;
    }
    return 0;
}

const char* name_of(ScalarType t) {
    switch (t) {
    case ScalarType::f64:
        return "double";
    case ScalarType::i32:
        return "int32";
    case ScalarType::i64:
        return "int64";
    case ScalarType::u64:
        return "uint64";
    case ScalarType::u8:
        return "uint8";
    case ScalarType::chr:
        return "char";
    }
    return "?";
}

/// "int32", "uint8", "float64", "string", ... for messages about a stored type.
std::string describe_type(hid_t type) {
    const std::size_t bits = H5Tget_size(type) * 8;
    switch (H5Tget_class(type)) {
    case H5T_INTEGER:
        return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT:
        return "float" + std::to_string(bits);
    case H5T_STRING:
        return "string";
    default:
        return "non-numeric type";
    }
}

/// Dataset or group path relative to the root: "particles/x" (a leading '/' is accepted).
/// Empty components, "." and ".." are rejected so every rank and HDF5 agree on the object.
std::string dataset_path(std::string_view name, const std::string& file) {
    std::string_view p = name;
    if (!p.empty() && p.front() == '/') p.remove_prefix(1);
    bool good = !p.empty() && p.back() != '/';
    std::size_t start = 0;
    while (good && start <= p.size()) {
        const std::size_t end = std::min(p.find('/', start), p.size());
        const std::string_view part = p.substr(start, end - start);
        good = !part.empty() && part != "." && part != "..";
        start = end + 1;
    }
    if (!good) {
        throw CheckpointError(file_context(file) + ": invalid object name '" + std::string(name) +
                              "' (expected a path like 'particles/x')");
    }
    return std::string(p);
}

/// "/" for the root, otherwise a dataset_path.
std::string object_path(std::string_view object, const std::string& file) {
    if (object.empty() || object == "/" || object == ".") return "/";
    return dataset_path(object, file);
}

/// Whether the object at `path` (from object_path) exists; intermediate groups checked one by
/// one since H5Lexists fails on a missing parent.
bool object_exists(hid_t file, const std::string& path) {
    if (path == "/") return true;
    std::size_t end = 0;
    while (end != std::string::npos) {
        end = path.find('/', end + 1);
        const std::string prefix = path.substr(0, end);
        const htri_t there = H5Lexists(file, prefix.c_str(), H5P_DEFAULT);
        if (there <= 0) {
            H5Eclear2(H5E_DEFAULT);
            return false;
        }
    }
    return true;
}

Hid link_create_plist(const std::string& context) {
    Hid lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, context, "H5Pcreate");
    checked(H5Pset_create_intermediate_group(lcpl.get(), 1), context,
            "H5Pset_create_intermediate_group");
    return lcpl;
}

/// FNV-1a 64: a cheap content fingerprint to check that "replicated" data really is.
std::uint64_t fingerprint(const void* data, std::size_t bytes) {
    std::uint64_t h = 14695981039346656037ull;
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h ^ bytes;
}

/// "" if `count` and the content agree on all ranks, else a message. Collective.
std::string check_identical(MPI_Comm comm, const void* data, std::size_t count,
                            std::size_t elem_size) {
    const std::uint64_t mine[2] = {count, fingerprint(data, count * elem_size)};
    std::uint64_t lo[2] = {0, 0};
    std::uint64_t hi[2] = {0, 0};
    MPI_Allreduce(mine, lo, 2, MPI_UINT64_T, MPI_MIN, comm);
    MPI_Allreduce(mine, hi, 2, MPI_UINT64_T, MPI_MAX, comm);
    if (lo[0] != hi[0]) {
        return "must be identical on all ranks, but sizes range from " + std::to_string(lo[0]) +
               " to " + std::to_string(hi[0]);
    }
    if (lo[1] != hi[1]) return "must be identical on all ranks, but the contents differ";
    return {};
}

/// fsync of a file or directory; "" or the reason.
std::string fsync_path(const std::string& path, bool directory) {
    const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0) return "cannot open '" + path + "' for fsync: " + std::strerror(errno);
    std::string err;
    if (::fsync(fd) != 0) err = "fsync of '" + path + "' failed: " + std::strerror(errno);
    ::close(fd);
    return err;
}

/// Free space and file size limit: MPI-IO drivers often report a failed write without errno.
std::string space_hint(const fs::path& dir) {
    std::string hint;
    struct statvfs st {};
    if (::statvfs(dir.empty() ? "." : dir.c_str(), &st) == 0) {
        const double free_mib =
            static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize) / (1024.0 * 1024.0);
        hint = "free space: " + std::to_string(static_cast<long long>(free_mib)) + " MiB";
    }
    rlimit lim{};
    if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
        hint += (hint.empty() ? "" : ", ") + std::string("file size limit (ulimit -f): ") +
                std::to_string(static_cast<long long>(lim.rlim_cur >> 20)) + " MiB";
    }
    return hint.empty() ? "disk full?" : "disk full? " + hint;
}

/// Attribute value for write_attribute: one of int64, double, fixed-length string.
struct AttrValue {
    ScalarType type;
    const void* data;
    std::size_t string_size; // >0 for strings
};

void write_attribute(hid_t file, const std::string& path, std::string_view object,
                     std::string_view name, const AttrValue& value) {
    const std::string ctx = attribute_context(path, object, name);
    const std::string obj = object_path(object, path);
    if (name.empty()) throw CheckpointError(ctx + ": empty attribute name");
    if (!object_exists(file, obj)) {
        Hid lcpl = link_create_plist(ctx);
        checked(H5Gcreate2(file, obj.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose, ctx,
                "H5Gcreate2");
    }
    Hid target = checked(H5Oopen(file, obj.c_str(), H5P_DEFAULT), H5Oclose, ctx, "H5Oopen");
    const std::string aname(name);
    const htri_t there = H5Aexists(target.get(), aname.c_str());
    if (there < 0) throw_hdf5(ctx, "H5Aexists");
    if (there > 0) checked(H5Adelete(target.get(), aname.c_str()), ctx, "H5Adelete");
    Hid type;
    if (value.string_size > 0) {
        type = checked(H5Tcopy(H5T_C_S1), H5Tclose, ctx, "H5Tcopy");
        checked(H5Tset_size(type.get(), value.string_size), ctx, "H5Tset_size");
        checked(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), ctx, "H5Tset_strpad");
    } else {
        type = checked(H5Tcopy(native_type(value.type)), H5Tclose, ctx, "H5Tcopy");
    }
    Hid space = checked(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate");
    Hid attr = checked(
        H5Acreate2(target.get(), aname.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose, ctx, "H5Acreate2");
    checked(H5Awrite(attr.get(), type.get(), value.data), ctx, "H5Awrite");
}

std::string local_message(const std::exception& e) {
    return e.what();
}

} // namespace

RowRange even_share(std::uint64_t n_total, int rank, int size) {
    const auto r = static_cast<std::uint64_t>(rank);
    const auto s = static_cast<std::uint64_t>(size);
    const std::uint64_t base = n_total / s;
    const std::uint64_t rem = n_total % s;
    return {r * base + std::min(r, rem), base + (r < rem ? 1 : 0)};
}

// --- Writer -------------------------------------------------------------------------------

template <class F> void Writer::collective(std::string_view what, F&& step) {
    if (m_state != State::open) {
        // The state is the same on every rank: a local throw is consistent.
        throw CheckpointError(file_context(m_path) + ": " + std::string(what) + " after " +
                              (m_state == State::committed ? "commit()" : "a failure"));
    }
    std::string err;
    try {
        step();
    } catch (const std::exception& e) {
        err = local_message(e);
        if (err.empty()) err = "unknown error";
    }
    if (auto msg = agree_on_error(m_comm, err)) fail(*msg);
}

void Writer::abandon() noexcept {
    m_state = State::failed;
    if (m_file >= 0) {
        const hid_t file = static_cast<hid_t>(m_file);
        m_file = -1;
        // HDF5 1.10 leaves a file whose H5Fclose failed (e.g. metadata flush on a full disk)
        // half-destroyed in its ID table, and crashes closing it again at MPI_Finalize. So
        // close only if a flush works on every rank; otherwise leave the (unlinked) file open
        // for HDF5 to close at exit, where a failure is harmless.
        int flushed = H5Fflush(file, H5F_SCOPE_LOCAL) >= 0 ? 1 : 0;
        MPI_Allreduce(MPI_IN_PLACE, &flushed, 1, MPI_INT, MPI_MIN, m_comm);
        if (flushed == 1) H5Fclose(file);
        H5Eclear2(H5E_DEFAULT);
    }
    if (m_rank == 0) {
        std::error_code ec;
        fs::remove(tmp_path(), ec);
    }
    MPI_Barrier(m_comm);
}

void Writer::fail(const std::string& message) {
    abandon();
    std::string hint;
    if (message.find("write failed") != std::string::npos ||
        message.find("flush") != std::string::npos) {
        hint = " (" + space_hint(fs::path(m_path).parent_path()) + ")";
    }
    throw CheckpointError(message + hint + " [checkpoint not written, " + tmp_path() + " removed]");
}

Writer::Writer(std::string final_path, MPI_Comm comm, std::string_view code_version)
    : m_path(std::move(final_path))
    , m_comm(comm) {
    quiet_hdf5();
    MPI_Comm_rank(m_comm, &m_rank);
    MPI_Comm_size(m_comm, &m_size);
    std::string err;
    if (m_rank == 0) {
        const fs::path parent = fs::path(m_path).parent_path();
        std::error_code ec;
        if (!parent.empty() && !fs::is_directory(parent, ec)) {
            err = file_context(tmp_path()) + ": cannot create, directory '" + parent.string() +
                  "' does not exist";
        }
    }
    if (auto msg = agree_on_error(m_comm, err)) {
        m_state = State::failed;
        throw CheckpointError(*msg);
    }
    collective("create", [&] {
        const std::string ctx = file_context(tmp_path());
        Hid fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, ctx, "H5Pcreate");
        checked(H5Pset_fapl_mpio(fapl.get(), m_comm, MPI_INFO_NULL), ctx, "H5Pset_fapl_mpio");
        // 1.10 format: checksummed superblock, object headers and chunk indices (readable by
        // HDF5 >= 1.10); the data itself is checksummed by the Fletcher32 filter.
        checked(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110), ctx,
                "H5Pset_libver_bounds");
        const hid_t file = H5Fcreate(tmp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
        if (file < 0) throw_hdf5(ctx, "H5Fcreate");
        m_file = file;
    });
    attribute("/", "format_version", format_version);
    attribute("/", "code_version", code_version);
    attribute("/", "writer_ranks", m_size);
}

Writer::~Writer() {
    if (m_state == State::open) abandon();
}

void Writer::write_global_impl(std::string_view name, const void* data, std::size_t count,
                               ScalarType type, int components) {
    std::string path;
    // Phase 1, local checks (agreed before any collective HDF5 call).
    collective("write_global", [&] {
        path = dataset_path(name, m_path);
        if (components < 1 || count % static_cast<std::size_t>(components) != 0) {
            throw CheckpointError(dataset_context(m_path, name) + ": " + std::to_string(count) +
                                  " values on rank " + std::to_string(m_rank) +
                                  " are not a whole number of rows of " +
                                  std::to_string(components) + " components");
        }
    });
    // Phase 2: row offsets and agreement on the shape.
    const std::uint64_t rows = count / static_cast<std::size_t>(components);
    std::uint64_t offset = 0;
    std::uint64_t total = 0;
    MPI_Exscan(&rows, &offset, 1, MPI_UINT64_T, MPI_SUM, m_comm);
    if (m_rank == 0) offset = 0; // MPI_Exscan leaves rank 0's result undefined
    MPI_Allreduce(&rows, &total, 1, MPI_UINT64_T, MPI_SUM, m_comm);
    int comp_range[2] = {-components, components};
    MPI_Allreduce(MPI_IN_PLACE, comp_range, 2, MPI_INT, MPI_MAX, m_comm);
    if (-comp_range[0] != comp_range[1]) {
        fail(dataset_context(m_path, name) + ": components differ between ranks (" +
             std::to_string(-comp_range[0]) + " to " + std::to_string(comp_range[1]) + ")");
    }
    // Phase 3, collective HDF5 calls.
    collective("write_global", [&] {
        const std::string ctx = dataset_context(tmp_path(), path);
        const hid_t file = static_cast<hid_t>(m_file);
        if (object_exists(file, path)) throw CheckpointError(ctx + ": already written");
        const int ndims = components == 1 ? 1 : 2;
        const hsize_t dims[2] = {total, static_cast<hsize_t>(components)};
        Hid dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, ctx, "H5Pcreate");
        if (total > 0) {
            const std::size_t row_bytes = size_of(type) * static_cast<std::size_t>(components);
            const hsize_t chunk_rows =
                std::min<hsize_t>(total, std::max<std::size_t>(1, chunk_bytes / row_bytes));
            const hsize_t chunk[2] = {chunk_rows, static_cast<hsize_t>(components)};
            checked(H5Pset_chunk(dcpl.get(), ndims, chunk), ctx, "H5Pset_chunk");
            checked(H5Pset_fletcher32(dcpl.get()), ctx, "H5Pset_fletcher32");
            // Allocate chunks when written: with the default (early) allocation of parallel
            // HDF5 every filtered chunk would first be written with fill values.
            checked(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_INCR), ctx, "H5Pset_alloc_time");
        }
        checked(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), ctx, "H5Pset_fill_time");
        Hid lcpl = link_create_plist(ctx);
        Hid space = checked(H5Screate_simple(ndims, dims, nullptr), H5Sclose, ctx, "H5Screate");
        Hid dset = checked(H5Dcreate2(file, path.c_str(), native_type(type), space.get(),
                                      lcpl.get(), dcpl.get(), H5P_DEFAULT),
                           H5Dclose, ctx, "H5Dcreate2");
        if (total == 0) return;
        if (rows > 0) {
            const hsize_t start[2] = {offset, 0};
            const hsize_t cnt[2] = {rows, static_cast<hsize_t>(components)};
            checked(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr),
                    ctx, "H5Sselect_hyperslab");
        } else {
            checked(H5Sselect_none(space.get()), ctx, "H5Sselect_none");
        }
        const hsize_t mem_dims[1] = {std::max<hsize_t>(count, 1)};
        Hid mem = checked(H5Screate_simple(1, mem_dims, nullptr), H5Sclose, ctx, "H5Screate");
        if (count == 0) checked(H5Sselect_none(mem.get()), ctx, "H5Sselect_none");
        Hid dxpl = checked(H5Pcreate(H5P_DATASET_XFER), H5Pclose, ctx, "H5Pcreate");
        checked(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), ctx, "H5Pset_dxpl_mpio");
        const std::uint64_t dummy = 0;
        checked(H5Dwrite(dset.get(), native_type(type), mem.get(), space.get(), dxpl.get(),
                         count > 0 ? data : &dummy),
                ctx, "H5Dwrite");
    });
}

void Writer::write_replicated_impl(std::string_view name, const void* data, std::size_t count,
                                   ScalarType type) {
    std::string path;
    collective("write_replicated", [&] { path = dataset_path(name, m_path); });
    const std::string differ = check_identical(m_comm, data, count, size_of(type));
    if (!differ.empty()) fail(dataset_context(m_path, path) + ": replicated data " + differ);
    // Stored once: rank 0 contributes all rows, the others none.
    write_global_impl(path, data, m_rank == 0 ? count : 0, type, 1);
}

void Writer::write_attribute_impl(std::string_view object, std::string_view name, ScalarType type,
                                  const void* value, std::size_t string_size) {
    const std::size_t bytes = string_size > 0 ? string_size : size_of(type);
    const std::string differ = check_identical(m_comm, value, bytes, 1);
    if (!differ.empty()) {
        fail(attribute_context(m_path, object, name) + ": value " + differ);
    }
    collective("attribute", [&] {
        write_attribute(static_cast<hid_t>(m_file), tmp_path(), object, name,
                        AttrValue{type, value, string_size});
    });
}

void Writer::attribute(std::string_view object, std::string_view name, std::int64_t value) {
    write_attribute_impl(object, name, ScalarType::i64, &value, 0);
}

void Writer::attribute(std::string_view object, std::string_view name, double value) {
    write_attribute_impl(object, name, ScalarType::f64, &value, 0);
}

void Writer::attribute(std::string_view object, std::string_view name, std::string_view value) {
    // Fixed-length string of the exact size; HDF5 needs at least one byte.
    std::string text(value);
    if (text.empty()) text.push_back('\0');
    write_attribute_impl(object, name, ScalarType::chr, text.data(), text.size());
}

void Writer::commit() {
    attribute("/", "complete", std::int64_t{1});
    collective("commit", [&] {
        const std::string ctx = file_context(tmp_path());
        // H5F_SCOPE_GLOBAL: metadata written and MPI_File_sync called by the MPI-IO driver.
        checked(H5Fflush(static_cast<hid_t>(m_file), H5F_SCOPE_GLOBAL), ctx, "H5Fflush");
    });
    std::string err;
    if (H5Fclose(static_cast<hid_t>(m_file)) < 0) {
        err = file_context(tmp_path()) + ": H5Fclose failed: " + hdf5_errors();
    }
    m_file = -1;
    if (auto msg = agree_on_error(m_comm, err)) fail(*msg);
    if (m_rank == 0) {
        err = fsync_path(tmp_path(), false);
        if (err.empty()) {
            std::error_code ec;
            fs::rename(tmp_path(), m_path, ec);
            if (ec) {
                err = "cannot rename '" + tmp_path() + "' to '" + m_path + "': " + ec.message();
            } else {
                std::string parent = fs::path(m_path).parent_path().string();
                err = fsync_path(parent.empty() ? "." : parent, true);
                if (!err.empty()) fs::remove(m_path, ec); // not durable: not a checkpoint
            }
        }
        if (!err.empty()) err = file_context(m_path) + ": commit: " + err;
    }
    if (auto msg = agree_on_error(m_comm, err)) fail(*msg);
    m_state = State::committed;
    MPI_Barrier(m_comm);
}

// --- Reader -------------------------------------------------------------------------------

Reader::Reader(std::string path, MPI_Comm comm)
    : m_path(std::move(path))
    , m_comm(comm) {
    quiet_hdf5();
    MPI_Comm_rank(m_comm, &m_rank);
    MPI_Comm_size(m_comm, &m_size);
    const std::string ctx = file_context(m_path);
    std::string err;
    std::error_code ec;
    if (!fs::is_regular_file(m_path, ec)) err = ctx + ": no such file";
    if (auto msg = agree_on_error(m_comm, err)) throw CheckpointError(*msg);
    try {
        Hid fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, ctx, "H5Pcreate");
        checked(H5Pset_fapl_mpio(fapl.get(), m_comm, MPI_INFO_NULL), ctx, "H5Pset_fapl_mpio");
        const hid_t file = H5Fopen(m_path.c_str(), H5F_ACC_RDONLY, fapl.get());
        if (file < 0) {
            throw CheckpointError(
                ctx + ": not a readable HDF5 file (corrupt or truncated?): " + hdf5_errors());
        }
        m_file = file;
    } catch (const std::exception& e) {
        err = local_message(e);
    }
    if (err.empty()) {
        try {
            if (!has_attribute("/", "format_version")) {
                err = ctx + ": no root attribute 'format_version' (not a pyrobed checkpoint)";
            } else if (const std::int64_t v = attribute_int64("/", "format_version");
                       v > format_version || v < 1) {
                err = ctx + ": format_version " + std::to_string(v) + " is not supported (this " +
                      "build reads versions 1 to " + std::to_string(format_version) + ")";
            }
        } catch (const std::exception& e) {
            err = local_message(e);
        }
    }
    if (auto msg = agree_on_error(m_comm, err)) {
        if (m_file >= 0) H5Fclose(static_cast<hid_t>(m_file));
        H5Eclear2(H5E_DEFAULT);
        m_file = -1;
        throw CheckpointError(*msg);
    }
}

Reader::~Reader() {
    if (m_file >= 0) {
        H5Fclose(static_cast<hid_t>(m_file));
        H5Eclear2(H5E_DEFAULT);
    }
}

bool Reader::exists(std::string_view object) const {
    return object_exists(static_cast<hid_t>(m_file), object_path(object, m_path));
}

namespace {

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t* info, void* data) {
    if (info->type != H5L_TYPE_HARD) return 0;
    const hid_t obj = H5Oopen(group, name, H5P_DEFAULT);
    if (obj < 0) return -1;
    if (H5Iget_type(obj) == H5I_DATASET)
        static_cast<std::vector<std::string>*>(data)->push_back(name);
    H5Oclose(obj);
    return 0;
}

struct DatasetShape {
    hsize_t rows = 0;
    int components = 1;
};

DatasetShape shape_of(hid_t dset, const std::string& ctx) {
    Hid space = checked(H5Dget_space(dset), H5Sclose, ctx, "H5Dget_space");
    hsize_t dims[2] = {0, 1};
    const int ndims = H5Sget_simple_extent_ndims(space.get());
    if (ndims < 1 || ndims > 2) {
        throw CheckpointError(ctx + ": has " + std::to_string(ndims) +
                              " dimensions (expected 1 or 2)");
    }
    checked(H5Sget_simple_extent_dims(space.get(), dims, nullptr), ctx, "H5Sget_extent_dims");
    return {dims[0], ndims == 2 ? static_cast<int>(dims[1]) : 1};
}

Hid open_dataset(hid_t file, const std::string& path, std::string_view name) {
    const std::string ctx = dataset_context(path, name);
    const std::string p = dataset_path(name, path);
    if (!object_exists(file, p)) throw CheckpointError(ctx + ": no such dataset");
    return checked(H5Dopen2(file, p.c_str(), H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
}

} // namespace

std::vector<std::string> Reader::datasets() const {
    std::vector<std::string> names;
    const herr_t rc =
        H5Lvisit(static_cast<hid_t>(m_file), H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names);
    if (rc < 0) throw_hdf5(file_context(m_path), "H5Lvisit");
    std::sort(names.begin(), names.end());
    return names;
}

std::uint64_t Reader::global_rows(std::string_view dataset) const {
    Hid dset = open_dataset(static_cast<hid_t>(m_file), m_path, dataset);
    return shape_of(dset.get(), dataset_context(m_path, dataset)).rows;
}

int Reader::components(std::string_view dataset) const {
    Hid dset = open_dataset(static_cast<hid_t>(m_file), m_path, dataset);
    return shape_of(dset.get(), dataset_context(m_path, dataset)).components;
}

std::size_t Reader::buffer_size(std::string_view dataset, std::uint64_t first_row,
                                std::uint64_t n_rows) const {
    try {
        Hid dset = open_dataset(static_cast<hid_t>(m_file), m_path, dataset);
        const DatasetShape s = shape_of(dset.get(), dataset_context(m_path, dataset));
        if (first_row > s.rows || n_rows > s.rows - first_row) return 0;
        return n_rows * static_cast<std::size_t>(s.components);
    } catch (const std::exception&) {
        return 0; // reported collectively by read_rows_impl
    }
}

void Reader::read_rows_impl(std::string_view dataset, std::uint64_t first_row, std::uint64_t n_rows,
                            ScalarType type, void* out, std::size_t out_count) {
    const std::string ctx = dataset_context(m_path, dataset);
    Hid dset;
    Hid space;
    DatasetShape s;
    std::string err;
    // Phase 1, local checks, agreed before the collective read.
    try {
        dset = open_dataset(static_cast<hid_t>(m_file), m_path, dataset);
        s = shape_of(dset.get(), ctx);
        Hid ftype = checked(H5Dget_type(dset.get()), H5Tclose, ctx, "H5Dget_type");
        Hid ntype = checked(H5Tget_native_type(ftype.get(), H5T_DIR_DEFAULT), H5Tclose, ctx,
                            "H5Tget_native_type");
        if (H5Tequal(ntype.get(), native_type(type)) <= 0) {
            throw CheckpointError(ctx + ": stored as " + describe_type(ftype.get()) + ", read as " +
                                  name_of(type));
        }
        if (first_row > s.rows || n_rows > s.rows - first_row) {
            throw CheckpointError(ctx + ": rows [" + std::to_string(first_row) + ", " +
                                  std::to_string(first_row + n_rows) + ") requested on rank " +
                                  std::to_string(m_rank) + ", but the dataset has " +
                                  std::to_string(s.rows) + " rows");
        }
        PYROBED_VERIFY(out_count == n_rows * static_cast<std::size_t>(s.components),
                       "buffer of " << out_count << " for " << n_rows << " rows");
    } catch (const std::exception& e) {
        err = local_message(e);
    }
    if (auto msg = agree_on_error(m_comm, err)) throw CheckpointError(*msg);
    if (s.rows == 0) return; // nothing stored; every rank agrees
    // Phase 2, collective read.
    try {
        space = checked(H5Dget_space(dset.get()), H5Sclose, ctx, "H5Dget_space");
        if (n_rows > 0) {
            const hsize_t start[2] = {first_row, 0};
            const hsize_t cnt[2] = {n_rows, static_cast<hsize_t>(s.components)};
            checked(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr),
                    ctx, "H5Sselect_hyperslab");
        } else {
            checked(H5Sselect_none(space.get()), ctx, "H5Sselect_none");
        }
        const hsize_t mem_dims[1] = {std::max<hsize_t>(out_count, 1)};
        Hid mem = checked(H5Screate_simple(1, mem_dims, nullptr), H5Sclose, ctx, "H5Screate");
        if (out_count == 0) checked(H5Sselect_none(mem.get()), ctx, "H5Sselect_none");
        Hid dxpl = checked(H5Pcreate(H5P_DATASET_XFER), H5Pclose, ctx, "H5Pcreate");
        checked(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), ctx, "H5Pset_dxpl_mpio");
        std::uint64_t dummy = 0;
        checked(H5Dread(dset.get(), native_type(type), mem.get(), space.get(), dxpl.get(),
                        out_count > 0 ? out : &dummy),
                ctx, "H5Dread");
    } catch (const std::exception& e) {
        err = local_message(e);
    }
    if (auto msg = agree_on_error(m_comm, err)) throw CheckpointError(*msg);
}

bool Reader::has_attribute(std::string_view object, std::string_view name) const {
    const hid_t file = static_cast<hid_t>(m_file);
    const std::string obj = object_path(object, m_path);
    if (!object_exists(file, obj)) return false;
    const htri_t there =
        H5Aexists_by_name(file, obj.c_str(), std::string(name).c_str(), H5P_DEFAULT);
    if (there < 0) throw_hdf5(attribute_context(m_path, object, name), "H5Aexists_by_name");
    return there > 0;
}

namespace {

/// Opens attribute `name` of `object`, checking its class; `size` receives the stored size.
Hid open_attribute(hid_t file, const std::string& path, std::string_view object,
                   std::string_view name, H5T_class_t expected, const char* expected_name,
                   std::size_t* size) {
    const std::string ctx = attribute_context(path, object, name);
    const std::string obj = object_path(object, path);
    if (!object_exists(file, obj)) throw CheckpointError(ctx + ": no such object");
    const std::string aname(name);
    const htri_t there = H5Aexists_by_name(file, obj.c_str(), aname.c_str(), H5P_DEFAULT);
    if (there < 0) throw_hdf5(ctx, "H5Aexists_by_name");
    if (there == 0) throw CheckpointError(ctx + ": no such attribute");
    Hid attr = checked(H5Aopen_by_name(file, obj.c_str(), aname.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose, ctx, "H5Aopen_by_name");
    Hid type = checked(H5Aget_type(attr.get()), H5Tclose, ctx, "H5Aget_type");
    if (H5Tget_class(type.get()) != expected) {
        throw CheckpointError(ctx + ": stored as " + describe_type(type.get()) + ", read as " +
                              expected_name);
    }
    *size = H5Tget_size(type.get());
    return attr;
}

} // namespace

std::int64_t Reader::attribute_int64(std::string_view object, std::string_view name) const {
    std::size_t size = 0;
    Hid attr = open_attribute(static_cast<hid_t>(m_file), m_path, object, name, H5T_INTEGER,
                              "int64", &size);
    std::int64_t v = 0;
    checked(H5Aread(attr.get(), H5T_NATIVE_INT64, &v), attribute_context(m_path, object, name),
            "H5Aread");
    return v;
}

double Reader::attribute_double(std::string_view object, std::string_view name) const {
    std::size_t size = 0;
    Hid attr = open_attribute(static_cast<hid_t>(m_file), m_path, object, name, H5T_FLOAT, "double",
                              &size);
    double v = 0;
    checked(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v), attribute_context(m_path, object, name),
            "H5Aread");
    return v;
}

std::string Reader::attribute_string(std::string_view object, std::string_view name) const {
    const std::string ctx = attribute_context(m_path, object, name);
    std::size_t size = 0;
    Hid attr = open_attribute(static_cast<hid_t>(m_file), m_path, object, name, H5T_STRING,
                              "string", &size);
    Hid ftype = checked(H5Aget_type(attr.get()), H5Tclose, ctx, "H5Aget_type");
    if (H5Tis_variable_str(ftype.get()) > 0) {
        throw CheckpointError(ctx + ": variable-length strings are not supported");
    }
    std::string v(size, '\0');
    checked(H5Aread(attr.get(), ftype.get(), v.data()), ctx, "H5Aread");
    v.resize(std::min(v.size(), v.find('\0')));
    return v;
}

std::vector<std::string> Reader::verify_local() {
    std::vector<std::string> problems;
    const std::string ctx = file_context(m_path);
    auto note = [&](const std::exception& e) { problems.push_back(local_message(e)); };
    try {
        if (!has_attribute("/", "complete")) {
            problems.push_back(ctx + ": no root attribute 'complete' (not committed)");
        } else if (attribute_int64("/", "complete") != 1) {
            problems.push_back(ctx + ": root attribute 'complete' is not 1");
        }
    } catch (const std::exception& e) {
        note(e);
    }
    std::vector<std::string> names;
    try {
        names = datasets();
    } catch (const std::exception& e) {
        note(e);
        return problems;
    }
    const hid_t file = static_cast<hid_t>(m_file);
    for (const std::string& name : names) {
        const std::string dctx = dataset_context(m_path, name);
        try {
            Hid dset = open_dataset(file, m_path, name);
            const DatasetShape s = shape_of(dset.get(), dctx);
            if (s.rows == 0) continue;
            Hid ftype = checked(H5Dget_type(dset.get()), H5Tclose, dctx, "H5Dget_type");
            Hid ntype = checked(H5Tget_native_type(ftype.get(), H5T_DIR_DEFAULT), H5Tclose, dctx,
                                "H5Tget_native_type");
            const std::size_t row_bytes =
                H5Tget_size(ntype.get()) * static_cast<std::size_t>(s.components);
            Hid dcpl = checked(H5Dget_create_plist(dset.get()), H5Pclose, dctx, "H5Dget_dcpl");
            hsize_t chunk_rows = s.rows;
            if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
                hsize_t chunk[2] = {0, 0};
                if (H5Pget_chunk(dcpl.get(), 2, chunk) < 0) throw_hdf5(dctx, "H5Pget_chunk");
                chunk_rows = std::max<hsize_t>(chunk[0], 1);
            }
            unsigned flags = 0;
            std::size_t nelmts = 0;
            if (H5Pget_filter_by_id2(dcpl.get(), H5Z_FILTER_FLETCHER32, &flags, &nelmts, nullptr, 0,
                                     nullptr, nullptr) < 0) {
                H5Eclear2(H5E_DEFAULT);
                problems.push_back(dctx + ": no Fletcher32 checksum (not written by Writer?)");
            }
            // Whole chunks per rank, so every chunk is decoded (and its checksum checked)
            // exactly once; independent reads, so a bad chunk on one rank cannot stall others.
            const hsize_t n_chunks = (s.rows + chunk_rows - 1) / chunk_rows;
            const RowRange mine = even_share(n_chunks, m_rank, m_size);
            std::vector<unsigned char> buffer;
            // One chunk per read: a problem names the same chunk on any rank count.
            for (hsize_t c = mine.first; c < mine.first + mine.count; ++c) {
                const hsize_t r0 = c * chunk_rows;
                const hsize_t r1 = std::min(s.rows, (c + 1) * chunk_rows);
                Hid space = checked(H5Dget_space(dset.get()), H5Sclose, dctx, "H5Dget_space");
                const hsize_t start[2] = {r0, 0};
                const hsize_t cnt[2] = {r1 - r0, static_cast<hsize_t>(s.components)};
                checked(
                    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr),
                    dctx, "H5Sselect_hyperslab");
                const hsize_t mem_dims[1] = {(r1 - r0) * static_cast<hsize_t>(s.components)};
                Hid mem =
                    checked(H5Screate_simple(1, mem_dims, nullptr), H5Sclose, dctx, "H5Screate");
                buffer.resize((r1 - r0) * row_bytes);
                if (H5Dread(dset.get(), ntype.get(), mem.get(), space.get(), H5P_DEFAULT,
                            buffer.data()) < 0) {
                    problems.push_back(dctx + ": chunk " + std::to_string(c) + " (rows [" +
                                       std::to_string(r0) + ", " + std::to_string(r1) +
                                       ")) unreadable: " + hdf5_errors());
                }
            }
        } catch (const std::exception& e) {
            note(e);
        }
    }
    return problems;
}

std::vector<std::string> Reader::verify() {
    std::vector<std::string> local;
    try {
        local = verify_local();
    } catch (const std::exception& e) {
        local.push_back(local_message(e));
    }
    std::vector<std::string> all = allgather_strings(m_comm, local);
    std::vector<std::string> unique;
    for (std::string& p : all) {
        if (std::find(unique.begin(), unique.end(), p) == unique.end()) {
            unique.push_back(std::move(p));
        }
    }
    return unique;
}

} // namespace pyrobed::checkpoint

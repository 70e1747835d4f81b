#pragma once
// Checkpoint files: one HDF5 file per checkpoint, written and read collectively over an MPI
// communicator with the MPI-IO driver (docs/checkpoint-format.md).
//
// - Global datasets: every rank contributes rows; rank r's rows land at the sum of the row
//   counts of ranks < r (MPI_Exscan), so the file holds [N_total, components] in rank order,
//   independent of how it is read back later.
// - Every non-empty dataset is chunked with the Fletcher32 filter: HDF5 checksums each chunk
//   when writing and checks it on every read, so a flipped bit anywhere in the data is a read
//   error, detected on any rank count. Metadata uses the 1.10 file format (checksummed object
//   headers, superblock and chunk indices).
// - Atomic: data goes to `path + ".tmp"`; commit() writes the root attribute `complete`,
//   flushes, closes, fsyncs and renames. A file with the final name is always complete.
// - Failures (HDF5, I/O, disk full, inconsistent arguments across ranks) become one
//   CheckpointError on every rank (the lowest failing rank's message), never a hang in the next
//   collective; a failed Writer removes its .tmp and touches no other file.
//
// Every member function of Writer and Reader is collective (all ranks of the communicator call
// it, in the same order, with the same names) unless marked "local".
#include <mpi.h>

#include <concepts>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pyrobed::checkpoint {

/// A checkpoint could not be written or read: names the file, the dataset or attribute, and why
/// (with the innermost HDF5 error messages).
class CheckpointError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Written as root attribute `format_version`; a Reader rejects files with a newer version.
inline constexpr std::int64_t format_version = 1;

/// Element types of datasets. char is stored as signed 8-bit (text), uint8_t as unsigned.
template <class T>
concept Scalar =
    std::same_as<T, double> || std::same_as<T, std::int32_t> || std::same_as<T, std::int64_t> ||
    std::same_as<T, std::uint64_t> || std::same_as<T, std::uint8_t> || std::same_as<T, char>;

enum class ScalarType { f64, i32, i64, u64, u8, chr };

template <Scalar T> constexpr ScalarType scalar_type_of() {
    if constexpr (std::same_as<T, double>)
        return ScalarType::f64;
    else if constexpr (std::same_as<T, std::int32_t>)
        return ScalarType::i32;
    else if constexpr (std::same_as<T, std::int64_t>)
        return ScalarType::i64;
    else if constexpr (std::same_as<T, std::uint64_t>)
        return ScalarType::u64;
    else if constexpr (std::same_as<T, std::uint8_t>)
        return ScalarType::u8;
    else
        return ScalarType::chr;
}

/// Contiguous share of `n_total` rows for `rank` of `size` (the first n_total % size ranks get
/// one more). A convenient read partition for a restart on any rank count.
struct RowRange {
    std::uint64_t first = 0;
    std::uint64_t count = 0;
};
RowRange even_share(std::uint64_t n_total, int rank, int size);

/// Collective writer of one checkpoint file.
///
///     Writer w(dir / "checkpoint_000000001000.h5", comm, PYROBED_VERSION);
///     w.write_global<double>("particles/x", x_owned, 3);   // [N_total, 3], ordered by rank
///     w.write_replicated<std::int64_t>("feeder/state", state);
///     w.attribute("/", "step", step);
///     w.commit();                                          // atomic rename
///
/// Dataset and group names are paths relative to the root ("particles/x"); missing groups are
/// created. Root attributes written automatically: format_version, code_version, writer_ranks;
/// `complete` = 1 by commit().
class Writer {
public:
    /// Creates `final_path + ".tmp"` (truncating a stale one). The communicator must outlive
    /// the Writer.
    Writer(std::string final_path, MPI_Comm comm, std::string_view code_version);
    /// Without commit(): closes and removes the .tmp (best effort, never throws). Collective
    /// like everything else, which holds when every rank leaves the scope the same way (e.g.
    /// after a CheckpointError, which every rank gets).
    ~Writer();
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    /// Every rank contributes local.size() / components rows (0 allowed, N_total = 0 allowed).
    /// components == 1 gives a 1-D dataset [N_total], otherwise [N_total, components];
    /// `components` must agree across ranks.
    template <Scalar T>
    void write_global(std::string_view name, std::span<const T> local, int components = 1) {
        write_global_impl(name, local.data(), local.size(), scalar_type_of<T>(), components);
    }

    /// Small data identical on every rank (checked: size and content hash), stored once as a 1-D
    /// dataset.
    template <Scalar T> void write_replicated(std::string_view name, std::span<const T> data) {
        write_replicated_impl(name, data.data(), data.size(), scalar_type_of<T>());
    }
    /// Text (e.g. the resolved case file) as a replicated char dataset, checksummed like data.
    void write_text(std::string_view name, std::string_view text) {
        write_replicated<char>(name, std::span<const char>(text.data(), text.size()));
    }

    /// Attribute `name` on the object at path `object` ("/" = file root, "particles", or a
    /// dataset); missing groups are created, an existing attribute is replaced. Values must be
    /// the same on every rank (rank 0's value is stored). Strings: no embedded NUL.
    void attribute(std::string_view object, std::string_view name, std::int64_t value);
    void attribute(std::string_view object, std::string_view name, double value);
    void attribute(std::string_view object, std::string_view name, std::string_view value);
    template <std::integral I>
    requires(!std::same_as<I, std::int64_t>) void attribute(std::string_view object,
                                                            std::string_view name, I value) {
        attribute(object, name, static_cast<std::int64_t>(value));
    }
    void attribute(std::string_view object, std::string_view name, const char* value) {
        attribute(object, name, std::string_view(value));
    }

    /// Writes `complete` = 1, flushes (MPI_File_sync), closes, fsyncs, renames .tmp -> final
    /// path and fsyncs the directory; returns after a barrier. No other call is allowed after.
    void commit();

    const std::string& path() const { return m_path; } ///< final path (local)
    std::string tmp_path() const { return m_path + ".tmp"; }

private:
    void write_global_impl(std::string_view name, const void* data, std::size_t count,
                           ScalarType type, int components);
    void write_replicated_impl(std::string_view name, const void* data, std::size_t count,
                               ScalarType type);
    void write_attribute_impl(std::string_view object, std::string_view name, ScalarType type,
                              const void* value, std::size_t string_size);
    /// Checks the writer is usable, runs `step` (HDF5 calls that may throw on some ranks),
    /// agrees on failure; on failure abandons the file and throws on every rank.
    template <class F> void collective(std::string_view what, F&& step);
    void abandon() noexcept;
    [[noreturn]] void fail(const std::string& message);

    std::string m_path;
    MPI_Comm m_comm;
    int m_rank = 0;
    int m_size = 1;
    std::int64_t m_file = -1; // hid_t
    enum class State { open, committed, failed } m_state = State::open;
};

/// Collective reader of one checkpoint file. Metadata queries (exists, datasets, global_rows,
/// components, attributes) are local and give the same answer on every rank.
class Reader {
public:
    /// Opens read-only; throws CheckpointError if the file is missing, not HDF5, truncated or
    /// of a newer format_version. Does not check data: call verify() for that.
    Reader(std::string path, MPI_Comm comm);
    ~Reader();
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;

    bool exists(std::string_view object) const;                ///< local; group or dataset path
    std::vector<std::string> datasets() const;                 ///< local; all dataset paths, sorted
    std::uint64_t global_rows(std::string_view dataset) const; ///< local
    int components(std::string_view dataset) const;            ///< local; 1 for 1-D datasets

    /// Rows [first_row, first_row + n_rows) on this rank (any slice, 0 rows allowed), as
    /// n_rows * components values. T must be the stored element type.
    template <Scalar T>
    std::vector<T> read_rows(std::string_view dataset, std::uint64_t first_row,
                             std::uint64_t n_rows) {
        std::vector<T> out(buffer_size(dataset, first_row, n_rows));
        read_rows_impl(dataset, first_row, n_rows, scalar_type_of<T>(), out.data(), out.size());
        return out;
    }
    /// The whole dataset on every rank.
    template <Scalar T> std::vector<T> read_replicated(std::string_view dataset) {
        return read_rows<T>(dataset, 0, global_rows(dataset));
    }
    std::string read_text(std::string_view dataset) {
        const std::vector<char> v = read_replicated<char>(dataset);
        return {v.begin(), v.end()};
    }

    bool has_attribute(std::string_view object, std::string_view name) const; ///< local
    std::int64_t attribute_int64(std::string_view object, std::string_view name) const;
    double attribute_double(std::string_view object, std::string_view name) const;
    std::string attribute_string(std::string_view object, std::string_view name) const;

    /// Reads every dataset completely (chunks spread over the ranks), checking the Fletcher32
    /// checksums, and checks the root attributes `complete` and `format_version`. Returns the
    /// problems found, the same list on every rank; empty = the file is good.
    std::vector<std::string> verify();

    const std::string& path() const { return m_path; }

private:
    /// n_rows * components, or 0 if the range is invalid (reported by read_rows_impl).
    std::size_t buffer_size(std::string_view dataset, std::uint64_t first_row,
                            std::uint64_t n_rows) const;
    void read_rows_impl(std::string_view dataset, std::uint64_t first_row, std::uint64_t n_rows,
                        ScalarType type, void* out, std::size_t out_count);
    std::vector<std::string> verify_local();

    std::string m_path;
    MPI_Comm m_comm;
    int m_rank = 0;
    int m_size = 1;
    std::int64_t m_file = -1; // hid_t
};

} // namespace pyrobed::checkpoint

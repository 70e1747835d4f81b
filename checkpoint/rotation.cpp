#include "checkpoint/rotation.hpp"

#include "base/error.hpp"
#include "checkpoint/h5_file.hpp"
#include "checkpoint/mpi_agree.hpp"

#include <algorithm>
#include <cstdio>
#include <string_view>

namespace pyrobed::checkpoint {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view prefix = "checkpoint_";
constexpr std::string_view suffix = ".h5";
constexpr std::string_view tmp_suffix = ".h5.tmp";

bool is_stale_tmp(const std::string& name) {
    return name.size() > prefix.size() + tmp_suffix.size() && name.starts_with(prefix) &&
           name.ends_with(tmp_suffix);
}

} // namespace

fs::path checkpoint_path(const fs::path& dir, std::int64_t step) {
    PYROBED_VERIFY(step >= 0, "checkpoint step " << step);
    char name[64];
    std::snprintf(name, sizeof name, "checkpoint_%012lld.h5", static_cast<long long>(step));
    return dir / name;
}

std::optional<std::int64_t> checkpoint_step(const fs::path& file) {
    const std::string name = file.filename().string();
    if (name.size() < prefix.size() + 12 + suffix.size() || !name.starts_with(prefix) ||
        !name.ends_with(suffix)) {
        return std::nullopt;
    }
    const std::string_view digits =
        std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.size() > 18 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        return std::nullopt;
    }
    std::int64_t step = 0;
    for (const char c : digits) step = step * 10 + (c - '0');
    return step;
}

std::vector<CheckpointFile> list_checkpoints(const fs::path& dir) {
    std::vector<CheckpointFile> out;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        if (const auto step = checkpoint_step(it->path())) out.push_back({it->path(), *step});
    }
    std::sort(out.begin(), out.end(), [](const CheckpointFile& a, const CheckpointFile& b) {
        return a.step != b.step ? a.step > b.step : a.path > b.path;
    });
    return out;
}

std::vector<fs::path> prune(const fs::path& dir, int keep_n, MPI_Comm comm) {
    PYROBED_VERIFY(keep_n >= 1, "prune keeps " << keep_n << " checkpoints");
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    MPI_Barrier(comm); // no rank may still be reading a file about to be removed
    std::vector<std::string> removed;
    if (rank == 0) {
        std::error_code ec;
        const std::vector<CheckpointFile> files = list_checkpoints(dir);
        for (std::size_t i = static_cast<std::size_t>(keep_n); i < files.size(); ++i) {
            if (fs::remove(files[i].path, ec)) removed.push_back(files[i].path.string());
        }
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            if (is_stale_tmp(it->path().filename().string())) {
                std::error_code ec2;
                if (fs::remove(it->path(), ec2)) removed.push_back(it->path().string());
            }
        }
    }
    const std::vector<std::string> all = allgather_strings(comm, removed);
    return {all.begin(), all.end()};
}

NewestValid find_newest_valid(const fs::path& dir, MPI_Comm comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    // Rank 0's listing, so every rank tries the same files in the same order.
    std::vector<std::string> names;
    if (rank == 0) {
        for (const CheckpointFile& f : list_checkpoints(dir)) names.push_back(f.path.string());
    }
    names = allgather_strings(comm, names);
    NewestValid result;
    for (const std::string& name : names) {
        std::string reason;
        try {
            Reader reader(name, comm);
            const std::vector<std::string> problems = reader.verify();
            for (const std::string& p : problems) reason += (reason.empty() ? "" : "; ") + p;
        } catch (const CheckpointError& e) {
            reason = e.what(); // thrown on every rank alike
        }
        if (reason.empty()) {
            result.found = CheckpointFile{name, checkpoint_step(name).value_or(0)};
            return result;
        }
        result.skipped.push_back({name, reason});
    }
    return result;
}

} // namespace pyrobed::checkpoint

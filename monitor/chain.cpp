#include "monitor/chain.hpp"

#include "base/error.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace pyrobed::monitor {

using nlohmann::json;

std::string chain_path(const std::string& run_dir) {
    return run_dir + "/chain.json";
}

namespace {

std::optional<int> opt_int(const json& j, const char* key) {
    if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
    return j.at(key).get<int>();
}

std::string str(const json& j, const char* key) {
    return j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : "";
}

} // namespace

std::optional<ChainRecord> read_chain(const std::string& path) {
    std::ifstream in(path);
    if (!in) return std::nullopt;
    try {
        const json j = json::parse(in);
        ChainRecord c;
        c.state = j.at("state").get<std::string>();
        c.last_exit_code = opt_int(j, "last_exit_code");
        c.message = str(j, "message");
        c.current_job = str(j, "current_job");
        c.next_job = str(j, "next_job");
        c.chain_max = j.value("chain_max", 0);
        for (const auto& e : j.value("jobs", json::array())) {
            ChainJob job;
            job.job_id = str(e, "job_id");
            job.start = str(e, "start");
            job.end = str(e, "end");
            job.exit_code = opt_int(e, "exit_code");
            job.command = str(e, "command");
            c.jobs.push_back(job);
        }
        return c;
    } catch (const json::exception& e) {
        throw InputError(path + ": not a job chain record (" + e.what() + ")");
    }
}

void write_chain(const std::string& path, const ChainRecord& c) {
    json j;
    j["state"] = c.state;
    j["last_exit_code"] = c.last_exit_code ? json(*c.last_exit_code) : json(nullptr);
    j["message"] = c.message;
    j["current_job"] = c.current_job;
    j["next_job"] = c.next_job;
    j["chain_max"] = c.chain_max;
    j["jobs"] = json::array();
    for (const auto& job : c.jobs)
        j["jobs"].push_back({{"job_id", job.job_id},
                             {"start", job.start},
                             {"end", job.end},
                             {"exit_code", job.exit_code ? json(*job.exit_code) : json(nullptr)},
                             {"command", job.command}});
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << j.dump() << "\n";
        if (!out) throw std::runtime_error(tmp + ": cannot write the job chain record");
    }
    std::filesystem::rename(tmp, path);
}

std::string squeue_state(const std::string& job_id) {
    if (job_id.empty() || job_id.find_first_not_of("0123456789_") != std::string::npos) return "";
    const std::string cmd = "squeue -h -j " + job_id + " -o %T 2>/dev/null";
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    if (!pipe) return "";
    std::array<char, 128> buf{};
    std::string out;
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe.get())) out += buf.data();
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out.find('\n') == std::string::npos ? out : out.substr(0, out.find('\n'));
}

std::string render_chain(const ChainRecord& c,
                         const std::function<std::string(const std::string&)>& queue_state) {
    std::ostringstream out;
    out << "job chain: " << c.state << ", " << c.jobs.size() << " job(s) of at most "
        << c.chain_max;
    if (c.last_exit_code) out << ", last exit code " << *c.last_exit_code;
    out << "\n";
    if (!c.message.empty()) out << "  " << c.message << "\n";
    for (const auto& job : c.jobs) {
        out << "  job " << job.job_id << "  " << (job.command.empty() ? "-" : job.command) << "  "
            << job.start << " .. " << (job.end.empty() ? "(running)" : job.end);
        if (job.exit_code) out << "  exit " << *job.exit_code;
        out << "\n";
    }
    for (const auto& [label, id] :
         {std::pair<const char*, std::string>{"current", c.current_job}, {"next", c.next_job}}) {
        if (id.empty()) continue;
        const std::string q = queue_state ? queue_state(id) : "";
        if (!q.empty()) out << "  " << label << " job " << id << ": " << q << " (squeue)\n";
    }
    return out.str();
}

} // namespace pyrobed::monitor

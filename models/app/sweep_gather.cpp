#include "app/sweep_gather.hpp"

#include "app/subprocess.hpp"
#include "app/sweep_point.hpp"
#include "config/name_table.hpp"
#include "tuner/policy.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#ifndef SEHDR_SOURCE_DIR
#define SEHDR_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;

namespace sehdr::app {

namespace {

std::vector<std::string> split_csv_line(const std::string& line)
{
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char ch = line[i];
        if (quoted) {
            if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                cell += '"';
                ++i;
            } else if (ch == '"')
                quoted = false;
            else
                cell += ch;
        } else if (ch == '"')
            quoted = true;
        else if (ch == ',') {
            out.push_back(cell);
            cell.clear();
        } else if (ch != '\r')
            cell += ch;
    }
    out.push_back(cell);
    return out;
}

bool is_number(const std::string& t)
{
    if (t.empty()) return false;
    char* end = nullptr;
    errno = 0;
    std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size();
}

std::string csv_cell(const std::string& s)
{
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) {
        if (ch == '"') q += '"';
        q += (ch == '\n' || ch == '\r') ? ' ' : ch;
    }
    return q + "\"";
}

// Numbers of summary.json that are results: top-level numbers and the numeric
// leaves of its metric sections.  Wall-clock timings are not (they differ run to run).
void summary_numbers(const nlohmann::json& j, const std::string& prefix, MetricRow& out, int depth)
{
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string k = prefix.empty() ? it.key() : prefix + "_" + it.key();
        if (it->is_number())
            out.emplace_back(k, it->dump());
        else if (it->is_object() && depth < 2)
            summary_numbers(*it, k, out, depth + 1);
    }
}

}  // namespace

std::string last_metric_name(const std::string& column)
{
    // The unit suffix stays last, as in every name of the project (t_adj_s -> t_adj_last_s).
    static const char* units[] = {"_s", "_j", "_v", "_a", "_f", "_w", "_hz", "_db", "_ohm", "_ps", "_ns"};
    for (const char* u : units) {
        const std::string us(u);
        if (column.size() > us.size() && column.compare(column.size() - us.size(), us.size(), us) == 0)
            return column.substr(0, column.size() - us.size()) + "_last" + us;
    }
    return column + "_last";
}

MetricRow point_metrics(const fs::path& run_out)
{
    MetricRow m;
    std::ifstream in(run_out / "frames.csv");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("frames.csv is empty");
    const auto cols = split_csv_line(line);
    std::vector<std::string> last;
    int frames_to_lock = -1;
    const auto phase_col = std::find(cols.begin(), cols.end(), "tuner_phase") - cols.begin();
    const auto frame_col = std::find(cols.begin(), cols.end(), "frame") - cols.begin();
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        last = split_csv_line(line);
        if (frames_to_lock < 0 && std::size_t(phase_col) < last.size() &&
            last[phase_col] == config::name(tuner::Phase::locked))
            frames_to_lock = std::size_t(frame_col) < last.size() ? std::atoi(last[frame_col].c_str()) : 0;
    }
    if (last.empty()) throw std::runtime_error("frames.csv has no frame");
    std::map<std::string, std::string> lastv;
    for (std::size_t i = 0; i < cols.size() && i < last.size(); ++i) lastv[cols[i]] = last[i];
    // The contract's columns first, in its order.
    for (const char* c : {"t_adj_s", "sat_pixels", "corr", "mean_code"})
        m.emplace_back(last_metric_name(c), lastv.count(c) ? lastv[c] : "");
    m.emplace_back("frames_to_lock", std::to_string(frames_to_lock));
    static const std::set<std::string> skip = {"frame", "t_adj_s", "sat_pixels", "corr", "mean_code"};
    for (std::size_t i = 0; i < cols.size() && i < last.size(); ++i)
        if (!skip.count(cols[i]) && is_number(last[i])) m.emplace_back(last_metric_name(cols[i]), last[i]);

    std::ifstream sj(run_out / "summary.json");
    if (sj) {
        try {
            nlohmann::json j = nlohmann::json::parse(sj);
            nlohmann::json results = nlohmann::json::object();
            for (auto it = j.begin(); it != j.end(); ++it)
                if (it->is_number() && it.key() != "frames") results[it.key()] = *it;
            for (const char* section : {"metrics", "quality", "energy", "pixel_area"})
                if (j.contains(section) && j[section].is_object()) results[section] = j[section];
            MetricRow extra;
            summary_numbers(results, "", extra, 0);
            for (auto& e : extra)
                if (std::none_of(m.begin(), m.end(), [&](const auto& x) { return x.first == e.first; }))
                    m.push_back(std::move(e));
        } catch (const std::exception&) {
            // a summary.json that does not parse adds nothing; frames.csv already has the results
        }
    }
    return m;
}

GatherCounts gather_sweep(const fs::path& dir, bool plots)
{
    nlohmann::json sj;
    {
        std::ifstream in(dir / "sweep.json");
        if (!in) throw std::runtime_error(fmt::format("{}: no sweep.json: not a sweep directory", dir.string()));
        sj = nlohmann::json::parse(in);
    }
    const auto swept_keys = sj.at("swept_keys").get<std::vector<std::string>>();
    struct Row {
        std::string id, status, error, wall;
        std::vector<std::string> swept;
        MetricRow metrics;
    };
    std::vector<Row> rows;
    std::vector<std::string> metric_cols;
    std::set<std::string> metric_seen;
    GatherCounts n;
    for (const auto& p : sj.at("points")) {
        Row r;
        r.id = p.at("id").get<std::string>();
        for (const auto& kv : p.at("swept")) r.swept.push_back(kv[1].get<std::string>());
        const fs::path pd = dir / "points" / r.id;
        const auto st = read_point_status(pd);
        if (!st) {
            r.status = "failed";
            r.error = "not finished (no result yet in points/" + r.id + ")";
            ++n.unfinished;
        } else {
            r.wall = fmt::format("{:.3f}", st->wall_s);
            if (st->ok) {
                try {
                    r.metrics = point_metrics(pd / "out");
                    r.status = "ok";
                    ++n.ok;
                } catch (const std::exception& e) {
                    r.status = "failed";
                    r.error = std::string("outputs unreadable: ") + e.what();
                    ++n.failed;
                }
            } else {
                r.status = "failed";
                r.error = st->error;
                ++n.failed;
            }
        }
        for (const auto& [k, v] : r.metrics)
            if (metric_seen.insert(k).second) metric_cols.push_back(k);
        rows.push_back(std::move(r));
    }
    // The contract's metrics lead even when no point succeeded.
    for (const char* c : {"frames_to_lock", "mean_code_last", "corr_last", "sat_pixels_last", "t_adj_last_s"})
        if (!metric_seen.count(c)) metric_cols.insert(metric_cols.begin(), c);

    std::ostringstream csv;
    csv << "point,status";
    for (const auto& k : swept_keys) csv << "," << csv_cell(k);
    for (const auto& k : metric_cols) csv << "," << csv_cell(k);
    csv << ",wall_s,error\n";
    for (const auto& r : rows) {
        csv << r.id << "," << r.status;
        for (const auto& v : r.swept) csv << "," << csv_cell(v);
        std::map<std::string, std::string> mv(r.metrics.begin(), r.metrics.end());
        for (const auto& k : metric_cols) csv << "," << (mv.count(k) ? csv_cell(mv[k]) : "");
        csv << "," << r.wall << "," << csv_cell(r.error) << "\n";
    }
    write_file_atomic(dir / "sweep.csv", csv.str());

    if (plots) {
        const std::string script = std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_sweep.py";
        SpawnOptions opt;
        opt.stdout_file = opt.stderr_file = dir / "plots.log";
        const auto res = run_process({"/usr/bin/python3", script, dir.string()}, opt);
        if (!res.ok())
            std::cerr << "sehdr sweep: warning: plots not rendered (" << res.describe() << "; see "
                      << (dir / "plots.log").string() << ")\n";
    }
    return n;
}

}  // namespace sehdr::app

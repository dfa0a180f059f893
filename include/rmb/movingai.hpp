// rmb/movingai.hpp — readers for the MovingAI grid benchmark formats
// (N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 2012).
//
//  .map : "type octile", "height H", "width W", "map", then H rows of W
//         characters; '.', 'G', 'S' are passable, everything else blocked.
//  .scen: an optional "version 1" / "version 1.0" line, then one query per
//         line: bucket, map, width, height, start x, start y, goal x, goal y,
//         optimal length (tab or space separated; x = column, y = row). The map
//         field may be a path; its base name is matched.
// CRLF line endings are accepted. Malformed files throw FormatError naming the
// file and line.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grid.hpp"
#include "types.hpp"

namespace rmb::movingai {

class FormatError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct Map {
    std::string path;
    GridMatrix cells;  // 1 = blocked
};

struct Query {
    int bucket = 0;
    std::string map_name;
    Cell start;
    Cell goal;
    double optimal_length = 0.0;
    int line = 0;  // line number in the .scen file
};

inline bool passable(char c) { return c == '.' || c == 'G' || c == 'S'; }

inline std::string base_name(const std::string& path) {
    const auto slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

namespace detail {
inline std::ifstream open(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FormatError(path + ": cannot open the file");
    return in;
}
inline bool next_line(std::istream& in, std::string& line, int& number) {
    if (!std::getline(in, line)) return false;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
}
[[noreturn]] inline void fail(const std::string& path, int line, const std::string& what) {
    throw FormatError(path + ":" + std::to_string(line) + ": " + what);
}
inline int parse_int(const std::string& text, const std::string& path, int line, const char* field) {
    try {
        std::size_t used = 0;
        const long value = std::stol(text, &used);
        if (used != text.size() || value < -2147483647L || value > 2147483647L) throw std::invalid_argument(text);
        return static_cast<int>(value);
    } catch (const std::exception&) {
        fail(path, line, std::string(field) + " is not an integer: '" + text + "'");
    }
}
inline double parse_double(const std::string& text, const std::string& path, int line, const char* field) {
    try {
        std::size_t used = 0;
        const double value = std::stod(text, &used);
        if (used != text.size() || !(value >= 0.0) || value > 1e300) throw std::invalid_argument(text);
        return value;
    } catch (const std::exception&) {
        fail(path, line, std::string(field) + " is not a non-negative number: '" + text + "'");
    }
}
}  // namespace detail

inline Map read_map(const std::string& path) {
    auto in = detail::open(path);
    std::string line;
    int number = 0;
    int height = -1, width = -1;
    for (;;) {
        if (!detail::next_line(in, line, number)) detail::fail(path, number, "missing 'map' line before the grid");
        std::istringstream fields(line);
        std::string key, value, extra;
        fields >> key;
        if (key.empty()) continue;
        if (key == "map") break;
        if (!(fields >> value) || (fields >> extra)) detail::fail(path, number, "expected 'key value', got '" + line + "'");
        if (key == "type") continue;
        if (key == "height") height = detail::parse_int(value, path, number, "height");
        else if (key == "width") width = detail::parse_int(value, path, number, "width");
        else detail::fail(path, number, "unknown header key '" + key + "'");
    }
    if (height <= 0 || width <= 0)
        detail::fail(path, number, "header needs positive 'height' and 'width', got height " +
                                       std::to_string(height) + ", width " + std::to_string(width));
    if (static_cast<long long>(height) * width > (1LL << 31) - 1)
        detail::fail(path, number, "map of " + std::to_string(height) + " x " + std::to_string(width) + " is too large");
    Map map{path, GridMatrix(height, width)};
    for (int r = 0; r < height; ++r) {
        if (!detail::next_line(in, line, number))
            detail::fail(path, number, "the header says " + std::to_string(height) + " rows, the file has " +
                                           std::to_string(r));
        if (static_cast<int>(line.size()) != width)
            detail::fail(path, number, "row " + std::to_string(r) + " has " + std::to_string(line.size()) +
                                           " characters, the header says width " + std::to_string(width));
        for (int c = 0; c < width; ++c) map.cells(r, c) = passable(line[c]) ? 0 : 1;
    }
    while (detail::next_line(in, line, number))
        if (line.find_first_not_of(" \t") != std::string::npos)
            detail::fail(path, number, "more rows than the header's height " + std::to_string(height));
    return map;
}

// Reads the queries of a .scen file. When `map` is given, checks the map name,
// the dimensions and that every coordinate is inside it.
inline std::vector<Query> read_scen(const std::string& path, const Map* map = nullptr) {
    auto in = detail::open(path);
    std::string line;
    int number = 0;
    std::vector<Query> queries;
    while (detail::next_line(in, line, number)) {
        std::istringstream fields(line);
        std::vector<std::string> f;
        for (std::string w; fields >> w;) f.push_back(w);
        if (f.empty()) continue;
        if (f[0] == "version") {
            if (number != 1 || f.size() != 2 || (f[1] != "1" && f[1] != "1.0"))
                detail::fail(path, number, "unsupported version line '" + line + "'");
            continue;
        }
        if (f.size() != 9)
            detail::fail(path, number, "expected 9 fields (bucket map width height sx sy gx gy length), got " +
                                           std::to_string(f.size()));
        Query q;
        q.line = number;
        q.bucket = detail::parse_int(f[0], path, number, "bucket");
        q.map_name = base_name(f[1]);
        const int width = detail::parse_int(f[2], path, number, "width");
        const int height = detail::parse_int(f[3], path, number, "height");
        q.start = {detail::parse_int(f[5], path, number, "start y"), detail::parse_int(f[4], path, number, "start x")};
        q.goal = {detail::parse_int(f[7], path, number, "goal y"), detail::parse_int(f[6], path, number, "goal x")};
        q.optimal_length = detail::parse_double(f[8], path, number, "optimal length");
        if (map) {
            if (q.map_name != base_name(map->path))
                detail::fail(path, number, "names map '" + q.map_name + "', expected '" + base_name(map->path) + "'");
            if (width != map->cells.cols() || height != map->cells.rows())
                detail::fail(path, number, "gives size " + std::to_string(width) + " x " + std::to_string(height) +
                                               ", the map is " + std::to_string(map->cells.cols()) + " x " +
                                               std::to_string(map->cells.rows()));
            const Grid grid(map->cells);
            for (const auto& [what, cell] : {std::pair{"start", q.start}, std::pair{"goal", q.goal}})
                if (!grid.inside(cell))
                    detail::fail(path, number, std::string(what) + " (x " + std::to_string(cell.col) + ", y " +
                                                   std::to_string(cell.row) + ") is outside the map");
        }
        queries.push_back(q);
    }
    return queries;
}

}  // namespace rmb::movingai

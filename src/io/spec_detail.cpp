#include "io/spec_detail.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/io_error.hpp"

namespace dobshape::io::detail {

using json = nlohmann::json;

void fail(const std::string& path, const std::string& what) { throw InvalidArgument(path + ": " + what); }

std::string key_quoted(const std::string& key) {
    std::string q = json(key).dump(-1, ' ', false, json::error_handler_t::replace);
    if (q.size() > 42) {
        std::size_t cut = 40;
        while (cut > 1 && (static_cast<unsigned char>(q[cut]) & 0xC0) == 0x80) --cut;  // whole UTF-8 characters
        q = q.substr(0, cut) + "...\"";
    }
    return q;
}

void only_fields(const json& obj, const std::vector<SpecField>& table, std::string_view object, const std::string& path) {
    if (!obj.is_object()) fail(path, std::string("expected an object, got ") + obj.type_name());
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool ok = false;
        for (const SpecField& f : table) ok = ok || (object == f.object && it.key() == f.name);
        if (!ok) {
            std::string list;
            for (const SpecField& f : table)
                if (object == f.object) list += (list.empty() ? "" : ", ") + std::string("\"") + f.name + "\"";
            fail(path, "unknown field " + key_quoted(it.key()) + " (allowed: " + list + ")");
        }
    }
}

double number(const json& j, const std::string& path) {
    if (!j.is_number()) fail(path, std::string("expected a number, got ") + j.type_name());
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "not a finite number");
    return v;
}

double coefficient(const json& j, const std::string& path) {
    const double v = number(j, path);
    const double a = std::abs(v);
    if (a != 0.0 && !(a >= limits::kMinMagnitude && a <= limits::kMaxMagnitude))
        fail(path, "magnitude " + json(v).dump() + " outside the accepted range (zero or 1e-150 <= |x| <= 1e150, so "
                   "that products and ratios of two coefficients cannot overflow)");
    return v;
}

std::string read_spec_file(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_directory(fs::status(path, ec))) throw InvalidArgument(path + ": is a directory, not a spec file");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
        const int e = errno;
        throw InvalidArgument(path + ": cannot open the spec file: " + std::strerror(e));
    }
    std::string text;
    char buf[65536];
    bool read_error = false;
    while (text.size() <= limits::kMaxSpecBytes) {
        const std::size_t n = std::fread(buf, 1, sizeof buf, f);
        text.append(buf, n);
        if (n < sizeof buf) {
            read_error = std::ferror(f) != 0;
            break;
        }
    }
    const int e = errno;
    std::fclose(f);
    if (read_error) throw IoError(path + ": cannot read the spec file: " + std::strerror(e));
    if (text.size() > limits::kMaxSpecBytes)
        throw InvalidArgument(path + ": larger than " + std::to_string(limits::kMaxSpecBytes >> 20) +
                              " MiB, the limit for a spec file");
    return text;
}

}  // namespace dobshape::io::detail

#pragma once
/// \file spec_detail.hpp
/// \brief The checks that every spec reader shares (the design spec of spec.hpp and the robust
///        stability spec of robstab_io.hpp): one message format for a bad field, one list of the
///        allowed fields, one number check, one bounded file read. Internal to `io/`.

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/spec.hpp"

namespace dobshape::io::detail {

/// Throws InvalidArgument("path: what"): the message format of every spec error.
[[noreturn]] void fail(const std::string& path, const std::string& what);

/// A key as it appears in a message: JSON-quoted (control characters escaped, so a message stays
/// one line), cut to 40 characters so that a megabyte-long key does not make a megabyte message.
std::string key_quoted(const std::string& key);

/// Refuses a field of \p obj (which must be an object) that \p table does not list for
/// \p object, naming the allowed ones.
void only_fields(const nlohmann::json& obj, const std::vector<SpecField>& table, std::string_view object,
                 const std::string& path);

/// A finite JSON number.
double number(const nlohmann::json& j, const std::string& path);

/// A coefficient of a system (polynomial coefficient, root, gain, matrix entry, range bound): a
/// finite number, zero or of magnitude in [kMinMagnitude, kMaxMagnitude], so that the product and
/// the ratio of any two accepted values are finite normal doubles (1e±300 < DBL_MAX ≈ 1.8e308);
/// without the bound a finite 1e300 overflows in the first product (balancing, normalization)
/// and the error surfaces later without a field name.
double coefficient(const nlohmann::json& j, const std::string& path);

/// The text of a spec file, read in full: a missing file or a directory is an InvalidArgument,
/// and so is a file larger than limits::kMaxSpecBytes (read at most one byte past the limit, so
/// that an endless device such as /dev/zero is refused without reading it all); a read error is
/// an IoError. Messages start with \p path.
std::string read_spec_file(const std::string& path);

}  // namespace dobshape::io::detail

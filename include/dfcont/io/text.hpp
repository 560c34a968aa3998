#pragma once
// Checked text handling shared by every reader: numbers that must be the whole text, and values
// shown in messages safely (control bytes escaped, long values cut).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dfcont::io {

// The whole of `s` (spaces and tabs around allowed) is one number; a NUL or any other byte after
// it makes it not a number.
bool parse_double(const std::string& s, double& out);
// A case file's boolean: true, yes, on, 1 or false, no, off, 0; nothing for any other text.
std::optional<bool> parse_flag(const std::string& s);
// `s` for an error message: control bytes and bytes outside well-formed UTF-8 as \xNN, at most
// `max_bytes` bytes ("... (N bytes)").
std::string shown(const std::string& s, std::size_t max_bytes = 80);
// Position (1-based) of the first control byte (below 0x20 but tab, or 0x7f), 0 when none.
std::size_t control_byte(const std::string& s);
// Limits of the files a reader takes whole (a device such as /dev/zero never ends).
inline constexpr std::size_t kMaxCaseBytes = std::size_t{16} << 20, kMaxTableBytes = std::size_t{256} << 20;
// The bytes of a file, nothing when it cannot be opened; above `max_bytes` an error
// "<label>: larger than N MiB" (label names the file and what it should be).
std::optional<std::string> read_file(const std::string& path, std::size_t max_bytes, const std::string& label);
// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(const std::string& s);
// Same as a view into s (no copy).
std::string_view trim_view(std::string_view s);
// A name for a DOF, input or parameter: a letter, then letters, digits and '_' (it can head a CSV
// column, be a JSON key and a muParser variable).
bool is_name(const std::string& s);
// The candidate nearest to `word` by edit distance, when near enough to be a likely misspelling
// (at most a third of its letters, at least 2 edits allowed); "" otherwise.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);
// Units of `n` items (DOFs, inputs) from a comma-separated list: one entry for all, or one per
// item; an error naming `where` (file and key) otherwise. Empty text: n empty units.
std::vector<std::string> unit_list(const std::string& text, std::size_t n, const std::string& where);
// " (did you mean 'X'?)" for closest(), or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace dfcont::io

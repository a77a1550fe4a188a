#include "core/json_input.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

namespace fes::json_input {

using nlohmann::json;

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 32> buffer{};
  const auto end = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value).ptr;
  return std::string(buffer.data(), end);
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates,
                       const std::string& prefix) {
  for (const std::string& candidate : candidates) {
    if (editDistance(word, candidate) <= 3 || candidate.starts_with(word)) {
      return "did you mean \"" + prefix + candidate + "\"? ";
    }
  }
  return {};
}

std::string joined(const std::vector<std::string>& words) {
  std::string list;
  for (const std::string& word : words) list += (list.empty() ? "" : ", ") + word;
  return list;
}

std::string describeJson(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " " + text;
}

ParseOutcome parseStrict(const std::string& text) {
  struct Frame {
    bool is_array = false;
    std::string key;
    int index = -1;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames;
  std::string duplicate;
  const auto pathOf = [&frames](std::size_t count) {
    std::string path;
    for (std::size_t i = 0; i < count; ++i) {
      // appends one piece at a time (GCC 12 warns falsely on chained operator+ here)
      if (frames[i].is_array) {
        path += '[';
        path += std::to_string(frames[i].index);
        path += ']';
      } else {
        if (!path.empty()) path += '.';
        path += frames[i].key;
      }
    }
    return path;
  };
  const auto countElement = [&frames] {
    if (!frames.empty() && frames.back().is_array) ++frames.back().index;
  };
  const json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        countElement();
        frames.emplace_back();
        frames.back().is_array = event == json::parse_event_t::array_start;
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames.empty()) frames.pop_back();
        break;
      case json::parse_event_t::key:
        if (!frames.empty()) {
          frames.back().key = parsed.get<std::string>();
          if (!frames.back().keys.insert(frames.back().key).second && duplicate.empty()) {
            duplicate = pathOf(frames.size());
          }
        }
        break;
      case json::parse_event_t::value:
        countElement();
        break;
    }
    return true;
  };
  ParseOutcome outcome;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    outcome.error = "the file is empty";
    return outcome;
  }
  try {
    outcome.document = json::parse(text, callback);
  } catch (const json::exception& e) {
    std::string what = e.what();
    // drop nlohmann's "[json.exception.parse_error.101] " prefix, and its "; last read:
    // '...'", which quotes raw input (perhaps not UTF-8, perhaps long)
    if (const auto bracket = what.find("] ");
        what.starts_with("[json.") && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    if (const auto last = what.find("; last read:"); last != std::string::npos) {
      what.erase(last);
    }
    std::string field;
    if (!frames.empty() && !frames.back().is_array && !frames.back().key.empty()) {
      field = " (field \"" + pathOf(frames.size()) + "\")";
    }
    outcome.error = "not valid JSON: " + what + field;
    // JSON has no NaN or infinity: say so instead of "invalid literal"
    if (const auto* error = dynamic_cast<const json::parse_error*>(&e); error != nullptr) {
      const std::size_t end = std::min<std::size_t>(error->byte, text.size());
      for (std::size_t at = end >= 2 ? end - 2 : 0; at < end; ++at) {
        for (const char* word : {"NaN", "nan", "Infinity", "inf"}) {
          if (text.compare(at, std::strlen(word), word) != 0) continue;
          const std::size_t line =
              1 + static_cast<std::size_t>(std::count(
                      text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
          const std::size_t line_start = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
          const std::size_t column = line_start == std::string::npos ? at + 1 : at - line_start;
          outcome.error = "not valid JSON at line " + std::to_string(line) + ", column " +
                          std::to_string(column) + field +
                          ": NaN and Infinity are not JSON numbers; every number must be finite";
        }
      }
    }
    return outcome;
  }
  if (!duplicate.empty()) outcome.error = "field \"" + duplicate + "\" appears more than once";
  return outcome;
}

std::string unknownFields(const json& object, const std::string& prefix,
                          const std::vector<std::string>& allowed) {
  std::vector<std::string> unknown;
  std::string hint;
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    unknown.push_back("\"" + prefix + key + "\"");
    if (hint.empty()) hint = suggestion(key, allowed, prefix);
  }
  if (unknown.empty()) return {};
  return std::string(unknown.size() == 1 ? "unknown field " : "unknown fields ") + joined(unknown) +
         "; " + hint + "allowed fields" +
         (prefix.empty() ? "" : " of \"" + prefix.substr(0, prefix.size() - 1) + "\"") + ": " +
         joined(allowed);
}

}  // namespace fes::json_input

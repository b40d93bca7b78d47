#include "bounded_json.hpp"

#include <set>
#include <vector>

#include "evade/model_file/model_file_error.hpp"

namespace evade {
namespace {

// nlohmann quotes the input it read in its messages; keep raw bytes from the file out of ours.
std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return out;
}

}  // namespace

nlohmann::json parse_bounded_json(const char* begin, const char* end, int max_depth,
                                  uint64_t max_values, const std::string& source,
                                  const std::string& field, uint64_t base_offset) {
  using nlohmann::json;
  // One set of keys per open object; arrays need none.
  std::vector<std::set<std::string>> open_objects;
  uint64_t values = 0;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if (++values > max_values)
      throw ModelFileError(source, field,
                           "JSON has more than " + std::to_string(max_values) + " values");
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= max_depth)
          throw ModelFileError(source, field,
                               "JSON nested deeper than " + std::to_string(max_depth) + " levels");
        if (event == json::parse_event_t::object_start) open_objects.emplace_back();
        break;
      case json::parse_event_t::key: {
        const std::string& key = parsed.get_ref<const std::string&>();
        if (!open_objects.back().insert(key).second)
          throw ModelFileError(source, field,
                               "JSON key " + quote_for_message(key) + " appears twice");
        break;
      }
      case json::parse_event_t::object_end:
        open_objects.pop_back();
        break;
      default:
        break;
    }
    return true;
  };
  try {
    return json::parse(begin, end, check, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::parse_error& error) {
    // error.byte counts the bytes read, the offending one included.
    const uint64_t position = error.byte > 0 ? error.byte - 1 : 0;
    throw ModelFileError(source, field, "invalid JSON: " + printable(error.what()),
                         base_offset + position);
  } catch (const json::exception& error) {  // e.g. out_of_range for a number like 1e999
    throw ModelFileError(source, field, "invalid JSON: " + printable(error.what()));
  }
}

}  // namespace evade

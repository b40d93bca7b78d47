// RTDE packages: serialise into caller-owned buffers, parse from a complete package's bytes.
//
// Writers return the package's size, or 0 if it would not fit the buffer or a limit of
// rtde_protocol.hpp. Parsers take exactly one package (header included, as PackageStream hands
// it over), return false with an RtdeError naming the package, the field and the byte offset
// for anything malformed, truncated, oversized or trailing, and never read outside the span.
// Nothing here allocates: recipes, names and values live in fixed arrays.
#pragma once

#include <cstddef>
#include <cstdint>

#include "evade/rtde/rtde_error.hpp"
#include "evade/rtde/rtde_protocol.hpp"

namespace evade {
namespace rtde {

// A variable name list (the payload of a setup request): names of [A-Za-z0-9_], 1..kMaxNameBytes
// long, 1..kMaxRecipeFields of them.
struct VariableList {
  int count = 0;
  char names[kMaxRecipeFields][kMaxNameBytes + 1] = {};
};

// A recipe: the names asked for, the types the controller answered and the recipe id it gave.
struct Recipe {
  uint8_t id = 0;  // 0: the controller refused the setup
  VariableList variables;
  FieldType types[kMaxRecipeFields] = {};
  size_t payload_bytes = 0;  // bytes of the values in a data package (after the recipe id)
};

// One variable's value: the real types (DOUBLE, VECTOR3D, VECTOR6D) in `real`, the integer
// types in `integer` (UINT64 as its two's-complement bits).
struct FieldValue {
  double real[kMaxFieldElements];
  int64_t integer[kMaxFieldElements];
};

struct RecipeValues {
  uint8_t recipe_id = 0;
  FieldValue values[kMaxRecipeFields] = {};
};

struct ControllerVersion {
  uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
};

struct TextMessage {
  char message[kMaxTextBytes + 1] = {};
  char source[kMaxTextBytes + 1] = {};
  uint8_t level = 0;  // TextLevel
};

// A complete package: its type byte and payload (a view into the caller's bytes).
struct Package {
  uint8_t type = 0;
  const uint8_t* payload = nullptr;
  size_t payload_size = 0;
};

// --- writers ---
size_t write_protocol_version_request(uint8_t* buf, size_t cap, uint16_t version);
// A package with an empty payload (GET_URCONTROL_VERSION, START, PAUSE requests).
size_t write_empty(uint8_t* buf, size_t cap, PackageType type);
// The controller's one-byte answer to REQUEST_PROTOCOL_VERSION, START or PAUSE.
size_t write_accepted(uint8_t* buf, size_t cap, PackageType type, bool accepted);
size_t write_controller_version(uint8_t* buf, size_t cap, const ControllerVersion& v);
// Message and source must each be at most kMaxTextBytes long (0 otherwise).
size_t write_text_message(uint8_t* buf, size_t cap, const char* message, const char* source,
                          TextLevel level);
size_t write_setup_outputs_request(uint8_t* buf, size_t cap, double frequency,
                                   const VariableList& names);
size_t write_setup_inputs_request(uint8_t* buf, size_t cap, const VariableList& names);
// The controller's answer to a setup: recipe id + comma-separated types.
size_t write_setup_reply(uint8_t* buf, size_t cap, PackageType type, const Recipe& recipe);
// A data package of `recipe` (every type must be a value type).
size_t write_data_package(uint8_t* buf, size_t cap, const Recipe& recipe,
                          const RecipeValues& values);

// --- parsers ---
// Checks the header of a complete package of `size` bytes: size >= 3, declared size = size,
// size <= kMaxPackageBytes. `err` names the declared and actual sizes.
bool parse_package(const uint8_t* data, size_t size, Package* out, RtdeError* err);

bool parse_protocol_version_request(const Package& p, uint16_t* version, RtdeError* err);
// The one-byte answer to V, S or P: 0 or 1 (anything else is refused).
bool parse_accepted(const Package& p, bool* accepted, RtdeError* err);
bool parse_controller_version(const Package& p, ControllerVersion* out, RtdeError* err);
bool parse_text_message(const Package& p, TextMessage* out, RtdeError* err);
bool parse_setup_outputs_request(const Package& p, double* frequency, VariableList* names,
                                 RtdeError* err);
bool parse_setup_inputs_request(const Package& p, VariableList* names, RtdeError* err);
// The answer to a setup request for `recipe->variables`: fills id, types and payload_bytes.
// The type count must equal the names asked for.
bool parse_setup_reply(const Package& p, Recipe* recipe, RtdeError* err);
// A data package of `recipe` (its id must match, its length be exact).
bool parse_data_package(const Package& p, const Recipe& recipe, RecipeValues* out, RtdeError* err);
// The recipe id of a data package without decoding it (servers keep several input recipes).
bool peek_recipe_id(const Package& p, uint8_t* id, RtdeError* err);

// Parses "a,b,c" (as given on a command line or in a setup payload) into a VariableList.
// `where` names the package or option in the error.
bool parse_variable_names(const char* text, size_t len, const char* where, uint32_t base_offset,
                          VariableList* out, RtdeError* err);
// Index of `name` in the list, or -1.
int find_variable(const VariableList& list, const char* name);

}  // namespace rtde
}  // namespace evade

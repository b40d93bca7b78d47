#include "evade/rtde/rtde_package.hpp"

#include <cmath>
#include <cstring>

#include "evade/rtde/big_endian.hpp"

namespace evade {
namespace rtde {

namespace {

struct FieldTypeInfo {
  const char* name;
  int elements;
  size_t element_bytes;
};

constexpr FieldTypeInfo kFieldTypes[kNumFieldTypes] = {
    {"BOOL", 1, 1},         {"UINT8", 1, 1},         {"UINT32", 1, 4},    {"UINT64", 1, 8},
    {"INT32", 1, 4},        {"DOUBLE", 1, 8},        {"VECTOR3D", 3, 8},  {"VECTOR6D", 6, 8},
    {"VECTOR6INT32", 6, 4}, {"VECTOR6UINT32", 6, 4}, {"NOT_FOUND", 0, 0}, {"IN_USE", 0, 0},
};

const FieldTypeInfo& info(FieldType t) {
  return kFieldTypes[static_cast<int>(t)];
}

uint32_t off(size_t header_relative) {
  return static_cast<uint32_t>(header_relative);
}

// Starts a package: reserves the size, writes the type. finish() fills the size in.
class PackageWriter {
 public:
  PackageWriter(uint8_t* buf, size_t cap, PackageType type)
      : w_(buf, cap < kMaxPackageBytes ? cap : kMaxPackageBytes) {
    w_.u16(0);
    w_.u8(static_cast<uint8_t>(type));
  }
  BeWriter& w() { return w_; }
  size_t finish() {
    if (w_.overflow()) return 0;
    w_.patch_u16(0, static_cast<uint16_t>(w_.size()));
    return w_.overflow() ? 0 : w_.size();
  }

 private:
  BeWriter w_;
};

void write_names(BeWriter& w, const VariableList& names) {
  for (int i = 0; i < names.count; ++i) {
    if (i > 0) w.u8(',');
    w.bytes(names.names[i], std::strlen(names.names[i]));
  }
}

bool valid_name_char(uint8_t c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// Reads the payload as a parser of package `name`; offsets in errors count from the header.
class PayloadReader {
 public:
  PayloadReader(const Package& p, const char* name, RtdeError* err)
      : r_(p.payload, p.payload_size), name_(name), err_(err) {}
  BeReader& r() { return r_; }
  uint32_t at() const { return off(kHeaderBytes + r_.offset()); }
  bool truncated(const char* field, size_t need) {
    return fail(err_, at(), name_, "%s: package ends %zu bytes into the %zu-byte field", field,
                r_.remaining(), need);
  }
  bool end() {
    if (r_.remaining() == 0) return true;
    return fail(err_, at(), name_, "%zu bytes after the last field", r_.remaining());
  }
  const char* name() const { return name_; }
  RtdeError* err() { return err_; }

 private:
  BeReader r_;
  const char* name_;
  RtdeError* err_;
};

bool expect_type(const Package& p, PackageType type, RtdeError* err) {
  if (p.type == static_cast<uint8_t>(type)) return true;
  return fail(err, 2, package_type_name(static_cast<uint8_t>(type)),
              "type: expected '%c' (%u), got %u (%s)", static_cast<char>(type),
              static_cast<unsigned>(type), p.type, package_type_name(p.type));
}

bool read_length_prefixed(PayloadReader& pr, const char* field, char* out) {
  uint8_t len = 0;
  if (!pr.r().u8(&len)) return pr.truncated(field, 1);
  const uint8_t* bytes;
  if (!pr.r().bytes(&bytes, len))
    return fail(pr.err(), pr.at(), pr.name(), "%s: length %u, but only %zu bytes follow", field,
                len, pr.r().remaining());
  std::memcpy(out, bytes, len);
  out[len] = '\0';
  return true;
}

}  // namespace

const char* package_type_name(uint8_t type) {
  switch (type) {
    case 'V':
      return "REQUEST_PROTOCOL_VERSION";
    case 'v':
      return "GET_URCONTROL_VERSION";
    case 'M':
      return "TEXT_MESSAGE";
    case 'U':
      return "DATA_PACKAGE";
    case 'O':
      return "CONTROL_PACKAGE_SETUP_OUTPUTS";
    case 'I':
      return "CONTROL_PACKAGE_SETUP_INPUTS";
    case 'S':
      return "CONTROL_PACKAGE_START";
    case 'P':
      return "CONTROL_PACKAGE_PAUSE";
    default:
      return "unknown";
  }
}

const char* field_type_name(FieldType t) {
  return info(t).name;
}

bool parse_field_type(const char* text, size_t len, FieldType* out) {
  for (int i = 0; i < kNumFieldTypes; ++i) {
    const char* name = kFieldTypes[i].name;
    if (std::strlen(name) == len && std::memcmp(name, text, len) == 0) {
      *out = static_cast<FieldType>(i);
      return true;
    }
  }
  return false;
}

int field_elements(FieldType t) {
  return info(t).elements;
}
size_t field_bytes(FieldType t) {
  return info(t).elements * info(t).element_bytes;
}

// --- writers ---

size_t write_protocol_version_request(uint8_t* buf, size_t cap, uint16_t version) {
  PackageWriter pw(buf, cap, PackageType::kRequestProtocolVersion);
  pw.w().u16(version);
  return pw.finish();
}

size_t write_empty(uint8_t* buf, size_t cap, PackageType type) {
  PackageWriter pw(buf, cap, type);
  return pw.finish();
}

size_t write_accepted(uint8_t* buf, size_t cap, PackageType type, bool accepted) {
  PackageWriter pw(buf, cap, type);
  pw.w().u8(accepted ? 1 : 0);
  return pw.finish();
}

size_t write_controller_version(uint8_t* buf, size_t cap, const ControllerVersion& v) {
  PackageWriter pw(buf, cap, PackageType::kGetUrcontrolVersion);
  pw.w().u32(v.major);
  pw.w().u32(v.minor);
  pw.w().u32(v.bugfix);
  pw.w().u32(v.build);
  return pw.finish();
}

size_t write_text_message(uint8_t* buf, size_t cap, const char* message, const char* source,
                          TextLevel level) {
  const size_t ml = std::strlen(message), sl = std::strlen(source);
  if (ml > kMaxTextBytes || sl > kMaxTextBytes) return 0;
  PackageWriter pw(buf, cap, PackageType::kTextMessage);
  pw.w().u8(static_cast<uint8_t>(ml));
  pw.w().bytes(message, ml);
  pw.w().u8(static_cast<uint8_t>(sl));
  pw.w().bytes(source, sl);
  pw.w().u8(static_cast<uint8_t>(level));
  return pw.finish();
}

size_t write_setup_outputs_request(uint8_t* buf, size_t cap, double frequency,
                                   const VariableList& names) {
  PackageWriter pw(buf, cap, PackageType::kSetupOutputs);
  pw.w().f64(frequency);
  write_names(pw.w(), names);
  return pw.finish();
}

size_t write_setup_inputs_request(uint8_t* buf, size_t cap, const VariableList& names) {
  PackageWriter pw(buf, cap, PackageType::kSetupInputs);
  write_names(pw.w(), names);
  return pw.finish();
}

size_t write_setup_reply(uint8_t* buf, size_t cap, PackageType type, const Recipe& recipe) {
  PackageWriter pw(buf, cap, type);
  pw.w().u8(recipe.id);
  for (int i = 0; i < recipe.variables.count; ++i) {
    if (i > 0) pw.w().u8(',');
    const char* name = field_type_name(recipe.types[i]);
    pw.w().bytes(name, std::strlen(name));
  }
  return pw.finish();
}

size_t write_data_package(uint8_t* buf, size_t cap, const Recipe& recipe,
                          const RecipeValues& values) {
  PackageWriter pw(buf, cap, PackageType::kDataPackage);
  BeWriter& w = pw.w();
  w.u8(recipe.id);
  for (int i = 0; i < recipe.variables.count; ++i) {
    const FieldType t = recipe.types[i];
    const FieldValue& v = values.values[i];
    for (int e = 0; e < field_elements(t); ++e) {
      switch (t) {
        case FieldType::kBool:
        case FieldType::kUint8:
          w.u8(static_cast<uint8_t>(v.integer[e]));
          break;
        case FieldType::kUint32:
        case FieldType::kVector6Uint32:
          w.u32(static_cast<uint32_t>(v.integer[e]));
          break;
        case FieldType::kInt32:
        case FieldType::kVector6Int32:
          w.i32(static_cast<int32_t>(v.integer[e]));
          break;
        case FieldType::kUint64:
          w.u64(static_cast<uint64_t>(v.integer[e]));
          break;
        case FieldType::kDouble:
        case FieldType::kVector3d:
        case FieldType::kVector6d:
          w.f64(v.real[e]);
          break;
        case FieldType::kNotFound:
        case FieldType::kInUse:
          return 0;
      }
    }
    if (!field_is_value(t)) return 0;
  }
  return pw.finish();
}

// --- parsers ---

bool parse_package(const uint8_t* data, size_t size, Package* out, RtdeError* err) {
  if (size < kHeaderBytes)
    return fail(err, 0, "package", "size: %zu bytes; a package has a 3-byte header", size);
  BeReader r(data, size);
  uint16_t declared = 0;
  r.u16(&declared);
  uint8_t type = 0;
  r.u8(&type);
  if (declared < kHeaderBytes)
    return fail(err, 0, package_type_name(type), "size: declared %u, less than the 3-byte header",
                declared);
  if (declared > kMaxPackageBytes)
    return fail(err, 0, package_type_name(type), "size: declared %u, over the limit of %zu bytes",
                declared, kMaxPackageBytes);
  if (declared != size)
    return fail(err, 0, package_type_name(type), "size: declared %u, but the package has %zu bytes",
                declared, size);
  out->type = type;
  out->payload = data + kHeaderBytes;
  out->payload_size = size - kHeaderBytes;
  return true;
}

bool parse_protocol_version_request(const Package& p, uint16_t* version, RtdeError* err) {
  if (!expect_type(p, PackageType::kRequestProtocolVersion, err)) return false;
  PayloadReader pr(p, "REQUEST_PROTOCOL_VERSION", err);
  if (!pr.r().u16(version)) return pr.truncated("protocol version", 2);
  return pr.end();
}

bool parse_accepted(const Package& p, bool* accepted, RtdeError* err) {
  const char* name = package_type_name(p.type);
  if (p.type != 'V' && p.type != 'S' && p.type != 'P')
    return fail(err, 2, name, "type: %u is not an answer with an 'accepted' byte", p.type);
  PayloadReader pr(p, name, err);
  uint8_t a = 0;
  if (!pr.r().u8(&a)) return pr.truncated("accepted", 1);
  if (a > 1) return fail(err, kHeaderBytes, name, "accepted: %u, expected 0 or 1", a);
  *accepted = a == 1;
  return pr.end();
}

bool parse_controller_version(const Package& p, ControllerVersion* out, RtdeError* err) {
  if (!expect_type(p, PackageType::kGetUrcontrolVersion, err)) return false;
  PayloadReader pr(p, "GET_URCONTROL_VERSION", err);
  const char* fields[4] = {"major", "minor", "bugfix", "build"};
  uint32_t* dst[4] = {&out->major, &out->minor, &out->bugfix, &out->build};
  for (int i = 0; i < 4; ++i)
    if (!pr.r().u32(dst[i])) return pr.truncated(fields[i], 4);
  return pr.end();
}

bool parse_text_message(const Package& p, TextMessage* out, RtdeError* err) {
  if (!expect_type(p, PackageType::kTextMessage, err)) return false;
  PayloadReader pr(p, "TEXT_MESSAGE", err);
  if (!read_length_prefixed(pr, "message", out->message)) return false;
  if (!read_length_prefixed(pr, "source", out->source)) return false;
  if (!pr.r().u8(&out->level)) return pr.truncated("level", 1);
  if (out->level > 3)
    return fail(err, pr.at() - 1, "TEXT_MESSAGE", "level: %u, expected 0..3", out->level);
  return pr.end();
}

bool parse_variable_names(const char* text, size_t len, const char* where, uint32_t base_offset,
                          VariableList* out, RtdeError* err) {
  out->count = 0;
  if (len == 0) return fail(err, base_offset, where, "variable names: empty list");
  size_t start = 0;
  for (size_t i = 0; i <= len; ++i) {
    if (i < len && text[i] != ',') {
      const uint8_t c = static_cast<uint8_t>(text[i]);
      if (!valid_name_char(c))
        return fail(err, off(base_offset + i), where,
                    "variable %d: byte 0x%02x is not a letter, digit or '_'", out->count + 1, c);
      continue;
    }
    const size_t n = i - start;
    if (n == 0)
      return fail(err, off(base_offset + i), where, "variable %d: empty name", out->count + 1);
    if (n > kMaxNameBytes)
      return fail(err, off(base_offset + start), where,
                  "variable %d: name of %zu bytes, over the limit of %zu", out->count + 1, n,
                  kMaxNameBytes);
    if (out->count == kMaxRecipeFields)
      return fail(err, off(base_offset + start), where, "more than %d variables", kMaxRecipeFields);
    std::memcpy(out->names[out->count], text + start, n);
    out->names[out->count][n] = '\0';
    ++out->count;
    start = i + 1;
  }
  return true;
}

int find_variable(const VariableList& list, const char* name) {
  for (int i = 0; i < list.count; ++i)
    if (std::strcmp(list.names[i], name) == 0) return i;
  return -1;
}

bool parse_setup_outputs_request(const Package& p, double* frequency, VariableList* names,
                                 RtdeError* err) {
  if (!expect_type(p, PackageType::kSetupOutputs, err)) return false;
  PayloadReader pr(p, "CONTROL_PACKAGE_SETUP_OUTPUTS", err);
  if (!pr.r().f64(frequency)) return pr.truncated("frequency", 8);
  if (!std::isfinite(*frequency) || *frequency <= 0)
    return fail(err, kHeaderBytes, pr.name(), "frequency: %g Hz, expected a positive number",
                *frequency);
  const uint8_t* text;
  const uint32_t at = pr.at();
  const size_t n = pr.r().remaining();
  pr.r().bytes(&text, n);
  return parse_variable_names(reinterpret_cast<const char*>(text), n, pr.name(), at, names, err);
}

bool parse_setup_inputs_request(const Package& p, VariableList* names, RtdeError* err) {
  if (!expect_type(p, PackageType::kSetupInputs, err)) return false;
  PayloadReader pr(p, "CONTROL_PACKAGE_SETUP_INPUTS", err);
  const uint8_t* text;
  const size_t n = pr.r().remaining();
  pr.r().bytes(&text, n);
  return parse_variable_names(reinterpret_cast<const char*>(text), n, pr.name(), off(kHeaderBytes),
                              names, err);
}

bool parse_setup_reply(const Package& p, Recipe* recipe, RtdeError* err) {
  const char* name = package_type_name(p.type);
  if (p.type != 'O' && p.type != 'I')
    return fail(err, 2, name, "type: %u is not a setup reply", p.type);
  PayloadReader pr(p, name, err);
  if (!pr.r().u8(&recipe->id)) return pr.truncated("recipe id", 1);
  const char* text = reinterpret_cast<const char*>(p.payload + 1);
  const size_t len = p.payload_size - 1;
  int count = 0;
  size_t start = 0;
  recipe->payload_bytes = 0;
  for (size_t i = 0; i <= len; ++i) {
    if (i < len && text[i] != ',') continue;
    const uint32_t at = off(kHeaderBytes + 1 + start);
    if (count == recipe->variables.count)
      return fail(err, at, name, "types: more than the %d variables asked for",
                  recipe->variables.count);
    FieldType t;
    if (!parse_field_type(text + start, i - start, &t))
      return fail(err, at, name, "type of variable %d ('%s'): not an RTDE type name", count + 1,
                  recipe->variables.names[count]);
    recipe->types[count] = t;
    recipe->payload_bytes += field_bytes(t);
    ++count;
    start = i + 1;
  }
  if (count != recipe->variables.count)
    return fail(err, off(kHeaderBytes + p.payload_size), name,
                "types: %d given for the %d variables asked for", count, recipe->variables.count);
  return true;
}

bool peek_recipe_id(const Package& p, uint8_t* id, RtdeError* err) {
  if (!expect_type(p, PackageType::kDataPackage, err)) return false;
  PayloadReader pr(p, "DATA_PACKAGE", err);
  if (!pr.r().u8(id)) return pr.truncated("recipe id", 1);
  return true;
}

bool parse_data_package(const Package& p, const Recipe& recipe, RecipeValues* out, RtdeError* err) {
  if (!expect_type(p, PackageType::kDataPackage, err)) return false;
  PayloadReader pr(p, "DATA_PACKAGE", err);
  uint8_t id = 0;
  if (!pr.r().u8(&id)) return pr.truncated("recipe id", 1);
  if (id != recipe.id)
    return fail(err, kHeaderBytes, "DATA_PACKAGE", "recipe id: %u, expected %u", id, recipe.id);
  if (p.payload_size != 1 + recipe.payload_bytes)
    return fail(err, 0, "DATA_PACKAGE", "size: %zu bytes of values, recipe %u has %zu",
                p.payload_size - 1, id, recipe.payload_bytes);
  out->recipe_id = id;
  BeReader& r = pr.r();
  for (int i = 0; i < recipe.variables.count; ++i) {
    const FieldType t = recipe.types[i];
    if (!field_is_value(t))
      return fail(err, pr.at(), "DATA_PACKAGE", "variable %d ('%s'): recipe type %s", i + 1,
                  recipe.variables.names[i], field_type_name(t));
    FieldValue& v = out->values[i];
    for (int e = 0; e < field_elements(t); ++e) {
      uint8_t u8 = 0;
      uint32_t u32 = 0;
      int32_t i32 = 0;
      uint64_t u64 = 0;
      // The exact-length check above makes these reads succeed; checked anyway.
      bool ok = true;
      switch (t) {
        case FieldType::kBool:
        case FieldType::kUint8:
          ok = r.u8(&u8);
          if (t == FieldType::kBool && u8 > 1)
            return fail(err, pr.at() - 1, "DATA_PACKAGE", "variable %d ('%s'): BOOL byte %u", i + 1,
                        recipe.variables.names[i], u8);
          v.integer[e] = u8;
          break;
        case FieldType::kUint32:
        case FieldType::kVector6Uint32:
          ok = r.u32(&u32);
          v.integer[e] = u32;
          break;
        case FieldType::kInt32:
        case FieldType::kVector6Int32:
          ok = r.i32(&i32);
          v.integer[e] = i32;
          break;
        case FieldType::kUint64:
          ok = r.u64(&u64);
          v.integer[e] = static_cast<int64_t>(u64);
          break;
        default:
          ok = r.f64(&v.real[e]);
          break;
      }
      if (!ok) return pr.truncated(recipe.variables.names[i], field_bytes(t));
    }
  }
  return pr.end();
}

}  // namespace rtde
}  // namespace evade

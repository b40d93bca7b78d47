// RTDE protocol version 2 (Universal Robots' RTDE guide; /work/shared/rtde.md summarises it):
// package types, field types and this implementation's size limits.
//
// Every package is `uint16 size` (whole package, header included), `uint8 type`, payload; all
// numbers big-endian. The limits below are this implementation's, chosen so every buffer is
// sized once at set-up: a package or recipe beyond them is refused with a message, never
// truncated.
#pragma once

#include <cstddef>
#include <cstdint>

namespace evade {
namespace rtde {

constexpr uint16_t kProtocolVersion = 2;
constexpr size_t kHeaderBytes = 3;
constexpr size_t kMaxPackageBytes = 4096;  // the largest package read or written
constexpr int kMaxRecipeFields = 32;       // variables per recipe
constexpr size_t kMaxNameBytes = 48;       // one variable name, without its terminating NUL
constexpr size_t kMaxTextBytes = 255;      // a text message's message or source (uint8 length)
constexpr int kMaxRecipes = 8;             // recipes one connection may set up

enum class PackageType : uint8_t {
  kRequestProtocolVersion = 'V',
  kGetUrcontrolVersion = 'v',
  kTextMessage = 'M',
  kDataPackage = 'U',
  kSetupOutputs = 'O',
  kSetupInputs = 'I',
  kStart = 'S',
  kPause = 'P',
};
// "REQUEST_PROTOCOL_VERSION", ..., or "unknown" for a byte that is no package type.
const char* package_type_name(uint8_t type);

// Field types as the controller names them in a setup reply; kNotFound and kInUse are the two
// refusals (a name the controller does not know, an input another client holds).
enum class FieldType : uint8_t {
  kBool,
  kUint8,
  kUint32,
  kUint64,
  kInt32,
  kDouble,
  kVector3d,
  kVector6d,
  kVector6Int32,
  kVector6Uint32,
  kNotFound,
  kInUse,
};
constexpr int kNumFieldTypes = 12;
constexpr int kMaxFieldElements = 6;

const char* field_type_name(FieldType t);  // "BOOL", ..., "NOT_FOUND", "IN_USE"
// The type of a name as spelled in a setup reply; false for an unknown spelling.
bool parse_field_type(const char* text, size_t len, FieldType* out);
// Elements (1, 3 or 6) and bytes on the wire; 0 for NOT_FOUND / IN_USE.
int field_elements(FieldType t);
size_t field_bytes(FieldType t);
inline bool field_is_real(FieldType t) {
  return t == FieldType::kDouble || t == FieldType::kVector3d || t == FieldType::kVector6d;
}
inline bool field_is_value(FieldType t) {
  return t != FieldType::kNotFound && t != FieldType::kInUse;
}

// Text message levels (protocol 2).
enum class TextLevel : uint8_t { kException = 0, kError = 1, kWarning = 2, kInfo = 3 };

}  // namespace rtde
}  // namespace evade

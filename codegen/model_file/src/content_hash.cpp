#include "evade/model_file/content_hash.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace evade {

std::string sha256_hex(const uint8_t* data, size_t size) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int digest_size = 0;
  static const uint8_t kEmpty = 0;
  if (EVP_Digest(data ? data : &kEmpty, size, digest, &digest_size, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("sha256_hex: OpenSSL EVP_Digest failed");
  static const char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < digest_size; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

std::string tensor_content_hash(const std::vector<Tensor>& tensors) {
  const std::vector<uint8_t> data = serialize_tensor_data(tensors);
  return kContentHashPrefix + sha256_hex(data.data(), data.size());
}

}  // namespace evade

#include "api/content_hash.hpp"

#include <openssl/evp.h>

#include <cstddef>
#include <stdexcept>

namespace pitwall::api {

std::string sha256_hex(std::string_view data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * std::size_t{length});
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 0xf];
  }
  return out;
}

std::string content_hash(const nlohmann::json& inputs) {
  return sha256_hex(inputs.dump());
}

}  // namespace pitwall::api

#pragma once
// SHA-256 (OpenSSL's libcrypto) for API keys at rest and idempotent bodies; random ids and secrets
// from the kernel's CSPRNG (these are not simulation randomness, which stays seeded).
#include <string>
#include <string_view>

namespace veritas::server {

std::string sha256_hex(std::string_view data);
/// RFC 4648 base64 (with padding) to bytes; throws std::invalid_argument on bad input.
std::string base64_decode(std::string_view text);
/// `bytes` random bytes as lowercase hex.
std::string random_hex(std::size_t bytes);
/// 16 hex digits, unique enough for a request id (not a secret: no CSPRNG per request).
std::string request_id();

}  // namespace veritas::server

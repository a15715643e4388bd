#pragma once
// SHA-256 (FIPS 180-4) for traceability: capture sidecars, procedure and station file hashes.
// Incremental so that a capture can be hashed while it is written. OpenSSL's libcrypto does the
// work: it uses the CPU's SHA instructions where there are some (about 1.6 GB/s here, against
// 0.3 GB/s for a portable C++ implementation; a capture is hashed while it is written and again
// when its report checks it).
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX

namespace hilt {

class Sha256 {
 public:
  Sha256() noexcept;
  // A copy continues from the same bytes (a hash so far, while the original runs on).
  Sha256(const Sha256& other) noexcept;
  Sha256& operator=(const Sha256& other) noexcept;
  Sha256(Sha256&&) noexcept = default;
  Sha256& operator=(Sha256&&) noexcept = default;
  ~Sha256();
  void update(std::span<const std::uint8_t> data) noexcept;
  void update(std::string_view text) noexcept;
  // Finishes the hash; the object must not be updated afterwards.
  std::array<std::uint8_t, 32> digest() noexcept;
  std::string hex_digest() noexcept;

 private:
  struct FreeContext {
    void operator()(evp_md_ctx_st* context) const noexcept;
  };
  std::unique_ptr<evp_md_ctx_st, FreeContext> context_;
};

std::string sha256_hex(std::string_view text);
// Throws hilt::Error naming the file when it cannot be read.
std::string sha256_file_hex(const std::filesystem::path& path);

}  // namespace hilt

#include "core/sha256.hpp"

#include <openssl/evp.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/error.hpp"

namespace hilt {
namespace {

// libcrypto fails here only when it cannot allocate a few hundred bytes: nothing to recover.
void check(int ok) noexcept {
  if (ok != 1) std::abort();
}

}  // namespace

void Sha256::FreeContext::operator()(evp_md_ctx_st* context) const noexcept {
  EVP_MD_CTX_free(context);
}

Sha256::Sha256() noexcept : context_(EVP_MD_CTX_new()) {
  if (!context_) std::abort();
  check(EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr));
}

Sha256::Sha256(const Sha256& other) noexcept : context_(EVP_MD_CTX_new()) {
  if (!context_) std::abort();
  check(EVP_MD_CTX_copy_ex(context_.get(), other.context_.get()));
}

Sha256& Sha256::operator=(const Sha256& other) noexcept {
  if (this != &other) check(EVP_MD_CTX_copy_ex(context_.get(), other.context_.get()));
  return *this;
}

Sha256::~Sha256() = default;

void Sha256::update(std::span<const std::uint8_t> data) noexcept {
  check(EVP_DigestUpdate(context_.get(), data.data(), data.size()));
}

void Sha256::update(std::string_view text) noexcept {
  update(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::array<std::uint8_t, 32> Sha256::digest() noexcept {
  std::array<std::uint8_t, 32> out{};
  unsigned int size = 0;
  check(EVP_DigestFinal_ex(context_.get(), out.data(), &size));
  if (size != out.size()) std::abort();
  return out;
}

std::string Sha256::hex_digest() noexcept {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (std::uint8_t byte : digest()) {
    hex.push_back(kHex[byte >> 4]);
    hex.push_back(kHex[byte & 0xF]);
  }
  return hex;
}

std::string sha256_hex(std::string_view text) {
  Sha256 hash;
  hash.update(text);
  return hash.hex_digest();
}

std::string sha256_file_hex(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string() + ": " + std::strerror(errno));
  Sha256 hash;
  std::array<char, 1 << 16> chunk;
  while (in) {
    in.read(chunk.data(), chunk.size());
    hash.update(std::string_view(chunk.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw Error("error reading " + path.string());
  return hash.hex_digest();
}

}  // namespace hilt

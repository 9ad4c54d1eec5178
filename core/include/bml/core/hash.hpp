#pragma once
// SHA-256 checksums (OpenSSL), as lowercase hex, compatible with sha256sum.
#include <filesystem>
#include <string>
#include <string_view>

namespace bml {

std::string sha256_hex(std::string_view bytes);
// Streams the file; InputError if it cannot be read.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace bml

// SPDX-License-Identifier: MIT
#pragma once
// Output files that appear complete or not at all: written as PATH.tmp and renamed to PATH on
// commit, so a failed or interrupted run never leaves half a file at PATH.
#include <cstdio>
#include <string>
#include <string_view>

namespace hal::host {

class AtomicFile {
public:
    /// Opens PATH.tmp for writing; ok() tells whether that worked (error() says why not).
    explicit AtomicFile(std::string path);
    /// Not committed: closes and removes the temp file.
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    [[nodiscard]] bool ok() const { return file_ != nullptr; }
    /// The temp file's stream (null if it did not open or after commit/discard).
    [[nodiscard]] std::FILE* stream() const { return file_; }
    /// Flushes, closes and renames into place. False, with the temp file removed and error()
    /// set, if the file never opened, a write or the close failed, or the rename failed.
    [[nodiscard]] bool commit();
    /// Closes and removes the temp file; PATH is left as it was.
    void discard();
    /// One line, "PATH: what", after a failed open or commit.
    [[nodiscard]] const std::string& error() const { return error_; }

private:
    std::string path_;
    std::string tmpPath_;
    std::FILE* file_ = nullptr;
    std::string error_;
};

/// Writes text to path through an AtomicFile. False with "PATH: what" in error.
[[nodiscard]] bool writeFileAtomic(const std::string& path, std::string_view text, std::string& error);

}  // namespace hal::host

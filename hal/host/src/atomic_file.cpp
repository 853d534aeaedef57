// SPDX-License-Identifier: MIT
#include "hal_host/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <utility>

namespace hal::host {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmpPath_(path_ + ".tmp") {
    file_ = std::fopen(tmpPath_.c_str(), "wb");
    if (file_ == nullptr) {
        error_ = path_ + ": cannot create file: " + std::strerror(errno);
    }
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
    if (file_ != nullptr) {
        std::fclose(file_);
        file_ = nullptr;
        std::remove(tmpPath_.c_str());
    }
}

bool AtomicFile::commit() {
    if (file_ == nullptr) {
        if (error_.empty()) {
            error_ = path_ + ": file already closed";
        }
        return false;
    }
    const bool written = std::fflush(file_) == 0 && std::ferror(file_) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!written || !closed || std::rename(tmpPath_.c_str(), path_.c_str()) != 0) {
        error_ = path_ + ": write failed";
        std::remove(tmpPath_.c_str());
        return false;
    }
    return true;
}

bool writeFileAtomic(const std::string& path, std::string_view text, std::string& error) {
    AtomicFile file(path);
    if (!file.ok()) {
        error = file.error();
        return false;
    }
    if (std::fwrite(text.data(), 1, text.size(), file.stream()) != text.size()) {
        error = path + ": write failed";
        return false;  // the destructor removes the temp file
    }
    if (!file.commit()) {
        error = file.error();
        return false;
    }
    return true;
}

}  // namespace hal::host

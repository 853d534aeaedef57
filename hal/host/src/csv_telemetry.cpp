// SPDX-License-Identifier: MIT
#include "hal_host/csv_telemetry.hpp"

#include <cstdio>

namespace hal::host {

CsvTelemetry::CsvTelemetry(const std::string& path, int barrierCount)
    : out_(path), file_(out_.stream()), barrierCount_(barrierCount < 0 ? 0 : barrierCount) {
    if (file_ == nullptr) {
        return;
    }
    std::fputs("t_s,x,y,v,theta,a_nom,omega_nom,a,omega,z", file_);
    for (int i = 0; i < barrierCount_; ++i) {
        std::fprintf(file_, ",h1_%d,h2_%d,lg_a_%d,lg_omega_%d,rhs_%d", i, i, i, i, i);
    }
    std::fputc('\n', file_);
}

Status CsvTelemetry::publish(const TelemetryRecord& r) {
    if (file_ == nullptr) {
        return Status::Error;
    }
    const double tS = static_cast<double>(r.timeUs) * 1e-6;
    int n =
        std::fprintf(file_, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", tS, static_cast<double>(r.state.x),
                     static_cast<double>(r.state.y), static_cast<double>(r.state.v), static_cast<double>(r.state.theta),
                     static_cast<double>(r.uNom.x()), static_cast<double>(r.uNom.y()), static_cast<double>(r.u.x()),
                     static_cast<double>(r.u.y()), static_cast<double>(r.risk));
    for (int i = 0; i < barrierCount_ && n >= 0; ++i) {
        if (i < r.barrierCount) {
            const auto& b = r.barriers[static_cast<std::size_t>(i)];
            n = std::fprintf(file_, ",%.9g,%.9g,%.9g,%.9g,%.9g", static_cast<double>(b.h1), static_cast<double>(b.h2),
                             static_cast<double>(b.lgH2.x()), static_cast<double>(b.lgH2.y()),
                             static_cast<double>(b.rhs));
        } else {
            n = std::fputs(",,,,,", file_);  // no barrier this tick (nominal mode, braking)
        }
    }
    if (n < 0 || std::fputc('\n', file_) == EOF) {
        failed_ = true;
        return Status::Error;
    }
    return Status::Ok;
}

bool CsvTelemetry::finish() {
    if (file_ == nullptr) {
        return false;
    }
    file_ = nullptr;
    if (failed_) {
        out_.discard();
        return false;
    }
    return out_.commit();
}

}  // namespace hal::host

// SPDX-License-Identifier: MIT
#pragma once
// Telemetry as a per-tick CSV file (the simulator's --trace). Columns:
//   t_s,x,y,v,theta,a_nom,omega_nom,a,omega,z, then per barrier i: h1_i,h2_i,lg_a_i,lg_omega_i,rhs_i
// (the QP row lg . u >= rhs), every float printed with %.9g (round-trips exactly).
// Written to PATH.tmp and renamed to PATH by finish(), so a failed run leaves no half file.
#include <cstdio>
#include <string>

#include "hal/telemetry.hpp"
#include "hal_host/atomic_file.hpp"

namespace hal::host {

class CsvTelemetry final : public Telemetry {
public:
    /// Opens PATH.tmp; ok() tells whether that worked. barrierCount fixes the column set.
    CsvTelemetry(const std::string& path, int barrierCount);

    [[nodiscard]] bool ok() const { return file_ != nullptr; }
    [[nodiscard]] Status publish(const TelemetryRecord& record) override;
    /// Flushes, closes and renames into place. False (and the temp file removed) on any error.
    [[nodiscard]] bool finish();

private:
    AtomicFile out_;
    std::FILE* file_ = nullptr;  ///< out_'s stream while open
    int barrierCount_ = 0;
    bool failed_ = false;
};

}  // namespace hal::host

// Progress and cancellation for long work. Core code calls report(done, total, stage) now and
// then; the callback returns false to cancel, and the work then throws tactile::Cancelled.
#pragma once

#include "engine/core/error.h"

#include <functional>
#include <string>

namespace tactile {

/// Returns false to ask the work to stop.
using ProgressFn = std::function<bool(double fraction, const std::string& stage)>;

/// Calls fn (when set); throws Cancelled when it returns false.
inline void report_progress(const ProgressFn& fn, double fraction, const std::string& stage) {
  if (fn && !fn(fraction, stage)) throw Cancelled();
}

} // namespace tactile

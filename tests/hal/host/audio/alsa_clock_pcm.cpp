// SPDX-License-Identifier: MIT
// Test-only ALSA PCM plugin "earshot_clock" (an ioplug, loaded by alsa-lib from this module):
// a capture device that runs in real time on the monotonic clock, with no sound card. A
// non-blocking read finds only the frames whose time has come, and a reader that sleeps past the
// buffer overruns, as with a real microphone. Every channel of the frame due t seconds after the
// first start holds round(t * rate) mod 32768, so a test can tell which frames were lost.
//
//   pcm_type.earshot_clock { lib "/path/to/this/module.so" }
//   pcm.NAME { type earshot_clock
//              rate R        # offer only this rate (default: 8000-192000)
//              channels C    # offer only this channel count (default: 1-8)
//              suspend_at N  # suspend the stream once N frames were delivered (default: never)
//              fail_at N }   # disconnect the device once N frames were delivered (default: never)
#include <alsa/asoundlib.h>
#include <alsa/pcm_external.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>

namespace {

struct ClockPcm {
    snd_pcm_ioplug_t io{};
    int pipe[2] = {-1, -1};  // ioplug wants a poll descriptor; nothing is ever written to it
    bool started = false;
    timespec firstStart{};
    timespec runStart{};
    std::int64_t runOffset = 0;      // frame number (since the first start) of this run's first frame
    std::int64_t delivered = 0;      // frames read in this run
    snd_pcm_sframes_t position = 0;  // the last position reported (ioplug counts from its changes)
    std::int64_t totalDelivered = 0;
    std::int64_t suspendAt = -1;
    std::int64_t failAt = -1;
    bool suspended = false;
};

double secondsBetween(const timespec& a, const timespec& b) {
    return static_cast<double>(b.tv_sec - a.tv_sec) + 1e-9 * static_cast<double>(b.tv_nsec - a.tv_nsec);
}

timespec now() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t;
}

ClockPcm* self(snd_pcm_ioplug_t* io) { return static_cast<ClockPcm*>(io->private_data); }

int clockStart(snd_pcm_ioplug_t* io) {
    ClockPcm* p = self(io);
    p->runStart = now();
    if (!p->started) {
        p->started = true;
        p->firstStart = p->runStart;
    }
    p->runOffset = std::llround(secondsBetween(p->firstStart, p->runStart) * io->rate);
    p->delivered = 0;
    return 0;
}

int clockStop(snd_pcm_ioplug_t* /*io*/) { return 0; }

int clockPrepare(snd_pcm_ioplug_t* io) {
    self(io)->delivered = 0;
    self(io)->position = 0;
    return 0;
}

snd_pcm_sframes_t clockPointer(snd_pcm_ioplug_t* io) {
    ClockPcm* p = self(io);
    const auto buffer = static_cast<std::int64_t>(io->buffer_size);
    if (io->state != SND_PCM_STATE_RUNNING) {
        return p->position;  // stopped, suspended or gone: time stands still
    }
    if (p->failAt >= 0 && p->totalDelivered >= p->failAt) {
        snd_pcm_ioplug_set_state(io, SND_PCM_STATE_DISCONNECTED);
    } else if (!p->suspended && p->suspendAt >= 0 && p->totalDelivered >= p->suspendAt) {
        p->suspended = true;
        snd_pcm_ioplug_set_state(io, SND_PCM_STATE_SUSPENDED);
    }
    const auto due = static_cast<std::int64_t>(std::floor(secondsBetween(p->runStart, now()) * io->rate));
    if (due - p->delivered >= buffer) {
        return -EPIPE;  // the buffer is full: overrun
    }
    p->position = static_cast<snd_pcm_sframes_t>(due % buffer);
    return p->position;
}

snd_pcm_sframes_t clockTransfer(snd_pcm_ioplug_t* io, const snd_pcm_channel_area_t* areas, snd_pcm_uframes_t offset,
                                snd_pcm_uframes_t size) {
    ClockPcm* p = self(io);
    for (snd_pcm_uframes_t i = 0; i < size; ++i) {
        const auto frame = p->runOffset + p->delivered + static_cast<std::int64_t>(i);
        const auto value = static_cast<std::int16_t>(frame % 32768);
        for (unsigned c = 0; c < io->channels; ++c) {
            const snd_pcm_channel_area_t& a = areas[c];
            auto* base = static_cast<char*>(a.addr);
            const std::size_t bit = a.first + a.step * (offset + i);
            std::memcpy(base + bit / 8, &value, sizeof value);
        }
    }
    p->delivered += static_cast<std::int64_t>(size);
    p->totalDelivered += static_cast<std::int64_t>(size);
    return static_cast<snd_pcm_sframes_t>(size);
}

int clockClose(snd_pcm_ioplug_t* io) {
    ClockPcm* p = self(io);
    ::close(p->pipe[0]);
    ::close(p->pipe[1]);
    delete p;
    return 0;
}

snd_pcm_ioplug_callback_t makeCallbacks() {
    snd_pcm_ioplug_callback_t c{};
    c.start = clockStart;
    c.stop = clockStop;
    c.pointer = clockPointer;
    c.transfer = clockTransfer;
    c.close = clockClose;
    c.prepare = clockPrepare;
    return c;
}
const snd_pcm_ioplug_callback_t kCallbacks = makeCallbacks();

int constrain(snd_pcm_ioplug_t* io, long rate, long channels) {
    const unsigned access[] = {SND_PCM_ACCESS_RW_INTERLEAVED};
    const unsigned format[] = {SND_PCM_FORMAT_S16_LE};
    int err = snd_pcm_ioplug_set_param_list(io, SND_PCM_IOPLUG_HW_ACCESS, 1, access);
    if (err >= 0) err = snd_pcm_ioplug_set_param_list(io, SND_PCM_IOPLUG_HW_FORMAT, 1, format);
    if (err >= 0) {
        err = channels > 0
                  ? snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_CHANNELS, static_cast<unsigned>(channels),
                                                    static_cast<unsigned>(channels))
                  : snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_CHANNELS, 1, 8);
    }
    if (err >= 0) {
        err = rate > 0 ? snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_RATE, static_cast<unsigned>(rate),
                                                         static_cast<unsigned>(rate))
                       : snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_RATE, 8000, 192000);
    }
    if (err >= 0) err = snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_PERIOD_BYTES, 64, 1 << 20);
    if (err >= 0) err = snd_pcm_ioplug_set_param_minmax(io, SND_PCM_IOPLUG_HW_PERIODS, 2, 1024);
    return err;
}

}  // namespace

extern "C" {

SND_PCM_PLUGIN_DEFINE_FUNC(earshot_clock) {
    (void)root;
    long rate = 0;
    long channels = 0;
    long suspendAt = -1;
    long failAt = -1;
    snd_config_iterator_t i = nullptr;
    snd_config_iterator_t next = nullptr;
    snd_config_for_each(i, next, conf) {
        snd_config_t* n = snd_config_iterator_entry(i);
        const char* id = nullptr;
        if (snd_config_get_id(n, &id) < 0) continue;
        if (std::strcmp(id, "comment") == 0 || std::strcmp(id, "type") == 0 || std::strcmp(id, "hint") == 0) continue;
        long* field = std::strcmp(id, "rate") == 0         ? &rate
                      : std::strcmp(id, "channels") == 0   ? &channels
                      : std::strcmp(id, "suspend_at") == 0 ? &suspendAt
                      : std::strcmp(id, "fail_at") == 0    ? &failAt
                                                           : nullptr;
        if (field == nullptr || snd_config_get_integer(n, field) < 0) {
            return -EINVAL;
        }
    }
    if (stream != SND_PCM_STREAM_CAPTURE) {
        return -EINVAL;
    }
    auto* p = new ClockPcm;
    p->suspendAt = suspendAt;
    p->failAt = failAt;
    if (pipe2(p->pipe, O_NONBLOCK | O_CLOEXEC) < 0) {
        delete p;
        return -errno;
    }
    p->io.version = SND_PCM_IOPLUG_VERSION;
    p->io.name = "earshot test clock";
    p->io.flags = SND_PCM_IOPLUG_FLAG_MONOTONIC;
    p->io.poll_fd = p->pipe[0];
    p->io.poll_events = POLLIN;
    p->io.mmap_rw = 0;
    p->io.callback = &kCallbacks;
    p->io.private_data = p;
    int err = snd_pcm_ioplug_create(&p->io, name, stream, mode);
    if (err < 0) {
        ::close(p->pipe[0]);
        ::close(p->pipe[1]);
        delete p;
        return err;
    }
    err = constrain(&p->io, rate, channels);
    if (err < 0) {
        snd_pcm_ioplug_delete(&p->io);  // calls clockClose
        return err;
    }
    *pcmp = p->io.pcm;
    return 0;
}

SND_PCM_PLUGIN_SYMBOL(earshot_clock)

}  // extern "C"

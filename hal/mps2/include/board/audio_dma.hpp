// SPDX-License-Identifier: MIT
#pragma once
// DMA-style audio delivery: a periodic interrupt copies the next block of a PCM clip held in
// flash into a single-producer/single-consumer ring (what a DMA half-transfer interrupt does
// with microphone data), and DmaAudioSource is the hal::AudioSource the loop drains it through.
// A clip of several microphones is interleaved frame by frame; blocks, the horizon and lost
// audio are counted in frames, and the ring only ever holds whole frames.
#include <array>
#include <atomic>
#include <cstdint>

#include "hal/audio_source.hpp"

namespace earshot::mps2 {

/// Lock-free SPSC ring of int16 samples; the producer runs in an interrupt, the consumer in
/// thread mode. Capacity is a power of two; indices are free-running 32-bit counters.
template <std::uint32_t kCapacity>
class PcmRing {
    static_assert(kCapacity >= 16 && (kCapacity & (kCapacity - 1)) == 0, "power of two");
    static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

public:
    /// Producer side: stores all n samples, or none when they do not fit (returns false).
    bool push(const std::int16_t* samples, std::uint32_t n) {
        const std::uint32_t head = head_.load(std::memory_order_relaxed);
        const std::uint32_t tail = tail_.load(std::memory_order_acquire);
        if (kCapacity - (head - tail) < n) {
            return false;
        }
        for (std::uint32_t i = 0; i < n; ++i) {
            data_[(head + i) & (kCapacity - 1)] = samples[i];
        }
        head_.store(head + n, std::memory_order_release);
        return true;
    }
    /// Consumer side: moves up to maxSamples into out; returns how many.
    std::uint32_t pop(std::int16_t* out, std::uint32_t maxSamples) {
        const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
        const std::uint32_t head = head_.load(std::memory_order_acquire);
        const std::uint32_t available = head - tail;
        const std::uint32_t n = available < maxSamples ? available : maxSamples;
        for (std::uint32_t i = 0; i < n; ++i) {
            out[i] = data_[(tail + i) & (kCapacity - 1)];
        }
        tail_.store(tail + n, std::memory_order_release);
        return n;
    }
    [[nodiscard]] static constexpr std::uint32_t capacity() { return kCapacity; }

private:
    std::array<std::int16_t, kCapacity> data_{};
    std::atomic<std::uint32_t> head_{0};
    std::atomic<std::uint32_t> tail_{0};
};

inline constexpr std::uint32_t kAudioRingSamples = 512;  // 32 ms at 16 kHz, 1 KiB
using AudioRing = PcmRing<kAudioRingSamples>;

/// The "DMA engine": each interrupt delivers the next blockFrames of the clip into the ring.
/// A block that does not fit is dropped and counted (the consumer reports it as missing).
class ClipDma {
public:
    /// clip holds clipFrames frames of `channels` interleaved samples (1 or more).
    ClipDma(const std::int16_t* clip, std::uint32_t clipFrames, AudioRing& ring, std::uint32_t blockFrames,
            std::uint32_t channels = 1)
        : clip_(clip),
          clipFrames_(clipFrames),
          ring_(ring),
          block_(blockFrames),
          channels_(channels < 1 ? 1 : channels) {}

    /// Interrupt context.
    void onInterrupt() {
        const std::uint32_t pos = position_.load(std::memory_order_relaxed);
        if (pos >= clipFrames_) {
            return;
        }
        const std::uint32_t n = clipFrames_ - pos < block_ ? clipFrames_ - pos : block_;
        if (!ring_.push(clip_ + pos * channels_, n * channels_)) {
            dropped_.store(dropped_.load(std::memory_order_relaxed) + n, std::memory_order_release);
        }
        position_.store(pos + n, std::memory_order_release);
    }
    /// Frames the DMA has moved (delivered or dropped) so far.
    [[nodiscard]] std::uint32_t produced() const { return position_.load(std::memory_order_acquire); }
    /// Frames dropped because the ring was full.
    [[nodiscard]] std::uint32_t dropped() const { return dropped_.load(std::memory_order_acquire); }
    [[nodiscard]] bool exhausted() const { return produced() >= clipFrames_; }
    [[nodiscard]] std::uint32_t channels() const { return channels_; }

private:
    const std::int16_t* clip_;
    std::uint32_t clipFrames_;
    AudioRing& ring_;
    std::uint32_t block_;
    std::uint32_t channels_;
    std::atomic<std::uint32_t> position_{0};
    std::atomic<std::uint32_t> dropped_{0};
};

/// hal::AudioSource over the DMA ring. Releases frames only up to a horizon (the frame index
/// the next control tick is due at), so the detector state at a tick does not depend on how far
/// the interrupt got while the tick ran: the same samples as the host PIL run, every time.
class DmaAudioSource final : public hal::AudioSource {
public:
    DmaAudioSource(AudioRing& ring, const ClipDma& dma, int sampleRateHz)
        : ring_(ring), dma_(dma), rateHz_(sampleRateHz) {}
    ~DmaAudioSource() = default;

    void setHorizon(std::uint32_t frames) { horizon_ = frames; }

    hal::Status read(std::int16_t* buffer, int capacity, hal::AudioRead& out) override {
        out = hal::AudioRead{};
        const std::uint32_t dropped = dma_.dropped();
        if (dropped != reportedDropped_) {
            out.missingSamples = static_cast<int>(dropped - reportedDropped_);
            reportedDropped_ = dropped;
            consumed_ += static_cast<std::uint32_t>(out.missingSamples);
        }
        const std::uint32_t channels = dma_.channels();
        const std::uint32_t allowed = horizon_ > consumed_ ? horizon_ - consumed_ : 0u;
        const std::uint32_t want = capacity > 0 ? static_cast<std::uint32_t>(capacity) / channels : 0u;
        const std::uint32_t n = ring_.pop(buffer, (want < allowed ? want : allowed) * channels) / channels;
        consumed_ += n;
        out.samples = static_cast<int>(n * channels);
        return out.missingSamples > 0 ? hal::Status::Overrun : hal::Status::Ok;
    }
    int sampleRateHz() const override { return rateHz_; }
    int channels() const override { return static_cast<int>(dma_.channels()); }

private:
    AudioRing& ring_;
    const ClipDma& dma_;
    int rateHz_;
    std::uint32_t horizon_ = 0;
    std::uint32_t consumed_ = 0;
    std::uint32_t reportedDropped_ = 0;
};

}  // namespace earshot::mps2

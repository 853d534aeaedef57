// SPDX-License-Identifier: MIT
#pragma once
// Configuration of the robust detector.

namespace earshot::audio {

/// Configuration of RobustDetector. Cue definitions: docs/audio.md.
struct RobustConfig {
    int sampleRateHz = 16000;
    float frameMs = 8.0f;        ///< envelope frame (2 hops): keeps 33 Hz blows sharp
    float hopMs = 4.0f;          ///< 250 Hz envelope rate (Nyquist 125 Hz: no aliasing of 15-45 Hz)
    float highPassHz = 2000.0f;  ///< pre-filter: blows are broadband; engines, rumble and most of speech are not
    /// A second periodicity on the band's first difference (+6 dB per octave): the blows'
    /// clicks reach far above speech and machine noise, so the tilt weighs them more.
    bool tiltedBand = true;
    // Level cue: power dB of the high-passed frame over a low-percentile floor.
    float floorWindowS = 6.0f;
    float floorQuantile = 0.2f;
    int floorDecimation = 4;        ///< floor takes every n-th hop's level
    float floorFreezeMaxS = 10.0f;  ///< floor frozen while ON, for at most this long
    float snrLowDb = 0.5f;          ///< level score ramps from 0 at snrLowDb ...
    float snrHighDb = 2.5f;         ///< ... to 1 at snrHighDb (power dB)
    // Periodicity cue: detrended envelope, exponentially weighted autocorrelation, peak prominence.
    float detrendMs = 40.0f;
    float periodTauMs = 200.0f;
    float lagMinMs = 28.0f;  ///< 35.7 Hz
    float lagMaxMs = 72.0f;  ///< 13.9 Hz
    /// Periods shorter than the band are rejected: the band edges hold for a peak's sub-hop
    /// position, a comb of peaks closer than lagMinMs discounts its members, and an envelope
    /// that decorrelates within a hop (modulation at 60-125 Hz) has no periodicity.
    bool rejectShortPeriods = true;
    /// Rate stability: one-pole average (time constant stabilityTauMs, 0 turns the test off)
    /// of hops whose period moved by at most one hop; its score ramps from stabilityLow to
    /// stabilityHigh.
    float stabilityTauMs = 100.0f;
    float stabilityLow = 0.5f;
    float stabilityHigh = 0.8f;
    float periodLow = 0.30f;
    float periodHigh = 0.55f;
    // Impulsiveness cue: crest of the 1 ms envelope over a window, smoothed.
    float crestWindowMs = 64.0f;
    bool crestAboveFloor = true;  ///< crest of the power above the level floor (false: of the total)
    float crestTauMs = 60.0f;
    float crestLowDb = 5.2f;
    float crestHighDb = 6.2f;
    // ... and a pulse-shaped envelope period: (rho(T) + rho(T/2)) / 2 is 0 for a sinusoidal
    // (engine) modulation and positive for a train of short blows.
    float shapeLow = 0.01f;
    float shapeHigh = 0.05f;
    float shapeTauMs = 100.0f;  ///< one-pole smoothing of the shape (the chosen peak can jump)
    // Steadiness: the level score falls to 0 as the level decays from its peak over the window
    // (a slam's reverberation); a blow train holds its level. decayWindowMs = 0 turns it off.
    float decayWindowMs = 160.0f;
    float decayLowDb = 2.5f;
    float decayHighDb = 5.0f;
    float decaySmoothMs = 100.0f;   ///< one-pole average of the hop power the decay is measured on
    float periodDecayLowDb = 1.5f;  ///< ... and the energy lost from one period to the next
    float periodDecayHighDb = 3.0f;
    float periodDecaySmoothMs = 40.0f;
    // Decision on the combined score (the min of the cue scores).
    float scoreOn = 0.5f;
    float scoreOff = 0.2f;
    float onDelayMs = 60.0f;
    float offDelayMs = 200.0f;
    float confirmMs = 300.0f;  ///< for this long after turning ON, OFF takes only earlyOffMs (0: off)
    float earlyOffMs = 40.0f;
    float earlyOffScore = 0.5f;  ///< ... of a score below this (below the ON threshold)
    float silenceDbfs = -90.0f;  ///< below this frame level the input is digital silence (score 0)
    float faultTimeoutMs = 100.0f;
    float faultRecoverMs = 500.0f;

    /// The reduced configuration the before/after comparisons use (docs/audio.md).
    [[nodiscard]] static RobustConfig v1() {
        RobustConfig c;
        c.highPassHz = 700.0f;
        c.tiltedBand = false;
        c.crestAboveFloor = false;
        c.rejectShortPeriods = false;
        c.decayWindowMs = 0.0f;
        c.confirmMs = 0.0f;
        c.stabilityTauMs = 0.0f;
        c.periodLow = 0.20f;
        c.periodHigh = 0.45f;
        c.crestLowDb = 3.9f;
        c.crestHighDb = 4.7f;
        return c;
    }
};

}  // namespace earshot::audio

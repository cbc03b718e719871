// analog_trace: a real-valued signal recorded for the VCD so that a viewer
// drawing straight lines between records draws the model's exact waveform.
//
// SystemC's VCD writer prints a double with 16 significant digits ("%.16g")
// and GTKWave keeps a record only when its printed text changes.  A sample of
// a flat stretch that equals the previous one (or differs from it by less than
// the 16th digit) would be dropped by the viewer, which then interpolates a
// false ramp to the next change.  record() therefore writes the exact value,
// or, when its text equals the text recorded at the previous tick, the nearest
// double whose text differs (a few units of the 16th digit: ~1e-15 V at 1.5 V).
// Jumps are drawn by recording the left limit at the tick of the jump and the
// new value one tick later (the caller schedules that second record).
#pragma once

#include <systemc>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace sehdr::sc {

class analog_trace {
public:
    analog_trace(const char* name, double initial_v) : sig_(name, initial_v), exact_(initial_v) {}

    // The printed text of a value in SystemC's VCD writer.
    static std::string vcd_text(double v)
    {
        char b[40];
        std::snprintf(b, sizeof b, "%.16g", v);
        return b;
    }

    // Only a traced signal needs the text rule (a few snprintf per record, a
    // large share of a run's time when no VCD is written).
    void trace(sc_core::sc_trace_file* tf, const std::string& name)
    {
        sc_core::sc_trace(tf, sig_, name);
        traced_ = true;
    }

    void record(double v)
    {
        if (!traced_) {
            exact_ = v;
            sig_.write(v);
            return;
        }
        const auto& now = sc_core::sc_time_stamp();
        if (!started_ || now != tick_) {
            prev_text_ = vcd_text(sig_.read());  // what the VCD holds from the last tick
            tick_ = now;
            started_ = true;
        }
        exact_ = v;
        double w = v;
        // Away from zero by a few units of the 16th digit (1e-16 V near 0 V).
        for (double step = std::max(std::abs(v), 1.0) * 2e-16; vcd_text(w) == prev_text_ && step < 1e-6; step *= 2)
            w = v + (std::signbit(v) ? -step : step);
        sig_.write(w);
    }

    double exact() const { return exact_; }  // the model's value, without the display offset
    const sc_core::sc_signal<double, sc_core::SC_UNCHECKED_WRITERS>& signal() const { return sig_; }

private:
    sc_core::sc_signal<double, sc_core::SC_UNCHECKED_WRITERS> sig_;
    double exact_;
    sc_core::sc_time tick_;
    bool started_ = false;
    bool traced_ = false;
    std::string prev_text_;
};

}  // namespace sehdr::sc

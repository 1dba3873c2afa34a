#pragma once
/// \file design_report.hpp
/// \brief `dobshape report`: the design result plus data files, figures and a Markdown report.
///
/// Writes into DIR (created): result.json (as `dobshape design`), loop_shapes.dat (σ̄/σ_ min of
/// G, G_s = W2 G W1 and of the loop G K, columns: ω, G, Gs, GK), controller.dat (σ of K and
/// K∞), sensitivity.dat (σ̄ of S = (I − G K)⁻¹ and T = I − S), q.dat (|Q|, phase, SISO only),
/// step_disturbance.dat (every output after a unit step disturbance on output 1, for every
/// design, open-loop unstable plants included: a continuous loop is sampled exactly, ZOH of a
/// step being exact at the samples, on a window fitted to its settling; a discrete one runs at
/// its Ts), for continuous SISO specs the classical DOB baseline beside the loop-shaping Q:
/// baseline.dat (|1 − Q|, |Q| of both) and baseline_step.dat (both DOB loops alone after the
/// same step, when the classical loop is stable), report.md and, if gnuplot is on PATH, PNG
/// figures in the style of the paper figures (figures/style.gp).
///
/// Frequencies are in rad/s in the data files and in Hz on the figures. The grid spans 2.5
/// decades either side of where the loop acts (0 dB crossovers of the loop, the |S| peak, the
/// cut-off of Q), ends at Nyquist for a discrete design, reaches past Nyquist (marked) when a
/// sample rate is given, and is refined across lightly damped poles.
///
/// report.md: a summary table (4 significant digits; the test compares it with result.json),
/// "What the design means" (sentences chosen by rules on the computed numbers: ε_max against
/// 0.25, |Q(0)| or S(0) for a constant disturbance, the |S| peak against 6 dB with the gain
/// margin Ms/(Ms − 1) and phase margin 2 arcsin(1/(2 Ms)) it guarantees for SISO loops, the
/// cut-off of Q, the loop's bandwidth against Nyquist), one section per figure with a
/// one-sentence caption, the step response, how to wire the exported K (u = K y) and Q in the
/// two readings of Fig. 3 (synthesis/dob.hpp), the classical baseline and the residuals.
///
/// Nothing is written when the design fails. The files are written into a fresh private folder
/// beside DIR (same parent, `.DIR.tmpXXXXXX`, mkdtemp); at the end it is renamed to DIR in one
/// step, or, when DIR already exists, its files are renamed into DIR one by one (each atomic).
/// Any failure before that removes the staging folder and the parent folders this run created,
/// so a failed run leaves nothing behind.
/// Cost: one design, a few hundred frequency points per curve.
#include <ostream>
#include <string>
#include <vector>

#include "io/spec.hpp"

namespace dobshape::io {

/// Every file name the report may write into DIR (to refuse a DIR that holds the spec under
/// one of them).
const std::vector<std::string>& report_file_names();

/// Runs the design and writes the report into out_dir; progress lines go to `progress`.
/// \throws InvalidArgument / NumericalFailure as run_design(); IoError on I/O failure.
void write_design_report(const DesignSpec& spec, const std::string& spec_path, const std::string& out_dir,
                         std::ostream& progress);

}  // namespace dobshape::io

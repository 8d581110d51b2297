#pragma once
// The samples a line plot of a long series needs: M4 aggregation (U. Jugel et al., "M4: a
// visualization-oriented time series data aggregation", PVLDB 7(10), 2014).
//
// The series is cut into `buckets` runs of consecutive samples (bucket b holds the indices
// [b·n/buckets, (b+1)·n/buckets)); of each run the first and the last sample are kept,
// and those of its least and its largest value. A polyline through the kept samples, in
// their order, spans in every bucket exactly the vertical range of the whole series
// there, and joins the buckets as the series does. With about one bucket per pixel column
// of the plot, a chattering input keeps its full band and a one-sample spike is kept; 20 s
// at Ts = 1 ms (20 000 samples) drawn on 1000 buckets keeps at most 4000.
//
// NaN samples are never a bucket's least or largest (a NaN-only bucket keeps its first
// and last). A series of at most 4·buckets samples (or buckets = 0) is kept whole.
#include <cstddef>
#include <span>
#include <vector>

namespace syntune {

/// The kept indices, strictly increasing.
std::vector<std::size_t> line_envelope(std::span<const double> values, std::size_t buckets);

}  // namespace syntune

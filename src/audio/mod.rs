//! Decoding songs and resampling them to the analysis rate.

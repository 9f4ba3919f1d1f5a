//! Acoustic features, beats and temporal indexes.

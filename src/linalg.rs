//! Dense and banded linear algebra helpers (in progress)

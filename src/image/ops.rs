//! Whole-image operations (pbrt-v4 `util/image.cpp`): crop, flips,
//! resampling, pyramids, statistics, error metrics, filters, format
//! conversion.

use super::Image;

impl Image {}

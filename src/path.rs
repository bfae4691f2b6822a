//! Cutting path (paper §4): the reference path as a polyline of torch-tip positions, traversed
//! by arc length along the local tangent at the speed the controller sets.
//!
//! The paper's controller decides only how fast to move; the path decides where. A
//! [`CutPath`] maps an arc length `σ` (m, from the first point) to a position, the unit tangent
//! there, and the velocity `speed · tangent` (m/s). The paper's 1-DOF rig cuts straight lines
//! ([`CutPath::straight`]). Coordinates are in metres in whatever frame the caller chooses (e.g.
//! the robot base frame, as REP 103).

use nalgebra::{Point3, Unit, Vector3};

/// Why a polyline is not a valid cutting path (paper §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// A path needs at least two points.
    #[error("a cutting path needs at least 2 points, got {count}")]
    TooFewPoints {
        /// The number of points given.
        count: usize,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} of the cutting path has a non-finite coordinate")]
    NonFinite {
        /// The index of the point.
        index: usize,
    },
    /// Two consecutive points are equal, so their segment has no direction.
    #[error("segment {index} of the cutting path has zero length (points {index} and the next are equal)")]
    ZeroLengthSegment {
        /// The index of the segment, which is also the index of its first point.
        index: usize,
    },
    /// A segment's length, or the path length up to its end, exceeds `f64::MAX`.
    #[error("the cutting path length overflows at segment {index}")]
    LengthOverflow {
        /// The index of the segment, which is also the index of its first point.
        index: usize,
    },
}

/// One straight piece of the polyline.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    start: Point3<f64>,
    end: Point3<f64>,
    /// End minus start, m.
    delta: Vector3<f64>,
    tangent: Unit<Vector3<f64>>,
    /// Arc length at `start`, m.
    start_sigma: f64,
    /// m, finite and > 0.
    length: f64,
}

/// A reference cutting path (paper §4): a polyline of torch-tip positions, m, with precomputed
/// cumulative arc lengths. Arc lengths `σ` given to its methods are clamped to
/// [0, [`length`](Self::length)]; a NaN `σ` is taken as 0 (the start), so a position is always
/// on the path.
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use oxycut::path::CutPath;
/// // A 3-4-5 right angle: 3 m along x, then 4 m along y.
/// let path = CutPath::new(vec![
///     Point3::new(0.0, 0.0, 0.0),
///     Point3::new(3.0, 0.0, 0.0),
///     Point3::new(3.0, 4.0, 0.0),
/// ])?;
/// assert_eq!(path.length(), 7.0);
/// assert_eq!(path.point_at(5.0), Point3::new(3.0, 2.0, 0.0));
/// assert_eq!(path.velocity_at(5.0, 0.01), Vector3::new(0.0, 0.01, 0.0));
/// # Ok::<(), oxycut::path::PathError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CutPath {
    points: Vec<Point3<f64>>,
    segments: Vec<Segment>,
    /// A copy of the last segment, so lookups need no fallible indexing.
    last: Segment,
    length: f64,
}

/// The length of `delta` without spurious underflow or overflow: scaled by its largest
/// component first (a naive `norm()` returns 0 for components below ~1e-154 m).
fn scaled_norm(delta: &Vector3<f64>) -> (f64, Vector3<f64>) {
    let scale = delta.amax();
    if scale == 0.0 || !scale.is_finite() {
        return (scale, *delta);
    }
    let unit_ish = delta / scale;
    (scale * unit_ish.norm(), unit_ish)
}

impl CutPath {
    /// A path through `points` in order, m (paper §4: the sequence of torch-tip positions).
    ///
    /// Points may repeat non-consecutively (a closed contour returns to its start).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::path::{CutPath, PathError};
    /// let p = Point3::new(0.0, 0.0, 0.0);
    /// assert_eq!(CutPath::new(vec![p]), Err(PathError::TooFewPoints { count: 1 }));
    /// assert_eq!(CutPath::new(vec![p, p]), Err(PathError::ZeroLengthSegment { index: 0 }));
    /// ```
    ///
    /// # Errors
    /// [`PathError::TooFewPoints`] for fewer than 2 points; then, in this order,
    /// [`PathError::NonFinite`] naming the first point with a NaN or infinite coordinate,
    /// [`PathError::ZeroLengthSegment`] naming the first segment whose two points are equal,
    /// [`PathError::LengthOverflow`] naming the first segment where the length passes
    /// `f64::MAX`.
    pub fn new(points: Vec<Point3<f64>>) -> Result<Self, PathError> {
        if points.len() < 2 {
            return Err(PathError::TooFewPoints {
                count: points.len(),
            });
        }
        if let Some(index) = points
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(PathError::NonFinite { index });
        }
        let mut segments = Vec::with_capacity(points.len() - 1);
        let mut sigma = 0.0;
        for (index, pair) in points.windows(2).enumerate() {
            let [start, end] = pair else { continue };
            let delta = end - start;
            // For finite floats a − b == 0 only when a == b, so this is exactly "equal points".
            if delta == Vector3::zeros() {
                return Err(PathError::ZeroLengthSegment { index });
            }
            let (length, direction) = scaled_norm(&delta);
            let end_sigma = sigma + length;
            if !end_sigma.is_finite() {
                return Err(PathError::LengthOverflow { index });
            }
            segments.push(Segment {
                start: *start,
                end: *end,
                delta,
                tangent: Unit::new_normalize(direction),
                start_sigma: sigma,
                length,
            });
            sigma = end_sigma;
        }
        let Some(&last) = segments.last() else {
            return Err(PathError::TooFewPoints {
                count: points.len(),
            });
        };
        Ok(Self {
            points,
            segments,
            last,
            length: sigma,
        })
    }

    /// A straight path from `start` to `end`, m: the paper's 1-DOF rig (§7).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(0.3, 0.0, 0.0))?;
    /// assert_eq!(line.length(), 0.3);
    /// assert_eq!(line.tangent_at(0.1).into_inner(), Vector3::x());
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    ///
    /// # Errors
    /// As [`new`](Self::new): non-finite coordinates, or `start == end`.
    pub fn straight(start: Point3<f64>, end: Point3<f64>) -> Result<Self, PathError> {
        Self::new(vec![start, end])
    }

    /// The polyline's points, m, as given.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(1.0, 0.0, 0.0))?;
    /// assert_eq!(line.points().len(), 2);
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The total arc length, m: the sum of the segment lengths (paper §4).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(0.0, 3.0, 4.0))?;
    /// assert_eq!(line.length(), 5.0);
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn length(&self) -> f64 {
        self.length
    }

    /// `σ` clamped to [0, length], NaN → 0.
    fn clamp_sigma(&self, sigma: f64) -> f64 {
        if sigma.is_nan() {
            0.0
        } else {
            sigma.clamp(0.0, self.length)
        }
    }

    /// The segment containing the clamped `sigma`: at a vertex, the one starting there; at the
    /// end, the last. Binary search over the cumulative arc lengths.
    fn segment_at(&self, sigma: f64) -> &Segment {
        // Segments starting at or before σ; the first starts at 0 ≤ σ, so the count is ≥ 1.
        let index = self
            .segments
            .partition_point(|s| s.start_sigma <= sigma)
            .saturating_sub(1);
        self.segments.get(index).unwrap_or(&self.last)
    }

    /// The position at arc length `sigma`, m (clamped to [0, length]; NaN → the start).
    /// Vertices and the end point are returned exactly.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(2.0, 0.0, 0.0))?;
    /// assert_eq!(line.point_at(0.5), Point3::new(0.5, 0.0, 0.0));
    /// assert_eq!(line.point_at(-1.0), Point3::origin());
    /// assert_eq!(line.point_at(9.0), Point3::new(2.0, 0.0, 0.0));
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn point_at(&self, sigma: f64) -> Point3<f64> {
        let sigma = self.clamp_sigma(sigma);
        if sigma >= self.length {
            return self.last.end;
        }
        let seg = self.segment_at(sigma);
        let u = ((sigma - seg.start_sigma) / seg.length).clamp(0.0, 1.0);
        seg.start + seg.delta * u
    }

    /// The unit tangent (direction of travel) at arc length `sigma` (paper §4; clamped to
    /// [0, length], NaN → the start). At a vertex it is the tangent of the segment that starts
    /// there; at the end, the last segment's.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use oxycut::path::CutPath;
    /// let path = CutPath::new(vec![
    ///     Point3::origin(),
    ///     Point3::new(1.0, 0.0, 0.0),
    ///     Point3::new(1.0, 1.0, 0.0),
    /// ])?;
    /// assert_eq!(path.tangent_at(0.5).into_inner(), Vector3::x());
    /// assert_eq!(path.tangent_at(1.0).into_inner(), Vector3::y()); // the vertex
    /// assert_eq!(path.tangent_at(2.0).into_inner(), Vector3::y()); // the end
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn tangent_at(&self, sigma: f64) -> Unit<Vector3<f64>> {
        self.segment_at(self.clamp_sigma(sigma)).tangent
    }

    /// The torch velocity at arc length `sigma` for a tangential speed `speed`, m/s:
    /// `speed · tangent_at(sigma)` (paper §4). `speed` is used as given: a negative speed points
    /// backwards and a non-finite one gives a non-finite velocity (the controller's speeds are
    /// finite and in [0, `v_max`]).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(0.0, 0.0, -1.0))?;
    /// assert_eq!(line.velocity_at(0.2, 0.01), Vector3::new(0.0, 0.0, -0.01));
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn velocity_at(&self, sigma: f64, speed: f64) -> Vector3<f64> {
        self.tangent_at(sigma).into_inner() * speed
    }

    /// Whether arc length `sigma` has reached the end of the path (`σ ≥ length`; false for NaN).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(0.25, 0.0, 0.0))?;
    /// assert!(!line.is_finished(0.2) && line.is_finished(0.25) && line.is_finished(1.0));
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn is_finished(&self, sigma: f64) -> bool {
        sigma >= self.length
    }

    /// Everything the torch needs at arc length `sigma` for the speed `speed`, m/s (paper §4):
    /// the clamped arc length, the position, the tangent and the velocity.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use oxycut::path::CutPath;
    /// let line = CutPath::straight(Point3::origin(), Point3::new(0.3, 0.0, 0.0))?;
    /// let cmd = line.command(0.1, 0.012);
    /// assert_eq!(cmd.point, Point3::new(0.1, 0.0, 0.0));
    /// assert_eq!(cmd.velocity, Vector3::new(0.012, 0.0, 0.0));
    /// assert_eq!(line.command(1.0, 0.0).arc_length, 0.3);
    /// # Ok::<(), oxycut::path::PathError>(())
    /// ```
    pub fn command(&self, sigma: f64, speed: f64) -> MotionCommand {
        let arc_length = self.clamp_sigma(sigma);
        let tangent = self.tangent_at(arc_length);
        MotionCommand {
            arc_length,
            point: self.point_at(arc_length),
            tangent,
            speed,
            velocity: tangent.into_inner() * speed,
        }
    }
}

/// A motion command along the cutting path (paper §4): where the torch tip is and how it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionCommand {
    /// `σ`, the arc length from the path's start, m, clamped to [0, length].
    pub arc_length: f64,
    /// The torch-tip position at `σ`, m.
    pub point: Point3<f64>,
    /// The unit tangent at `σ` (direction of travel).
    pub tangent: Unit<Vector3<f64>>,
    /// The tangential speed, m/s, as given.
    pub speed: f64,
    /// `speed · tangent`, m/s.
    pub velocity: Vector3<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 1e-12;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    fn close(a: Point3<f64>, b: Point3<f64>) -> bool {
        (a - b).norm() < TOL
    }

    fn close_v(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).norm() < TOL
    }

    /// The 3-4-5 triangle, closed: 3 along x, 4 along y, 5 back to the origin.
    fn triangle() -> Result<CutPath, PathError> {
        CutPath::new(vec![
            p(0., 0., 0.),
            p(3., 0., 0.),
            p(3., 4., 0.),
            p(0., 0., 0.),
        ])
    }

    #[test]
    fn triangle_arc_lengths_points_and_tangents() -> Result<(), PathError> {
        let t = triangle()?;
        assert_eq!(t.length(), 12.0);
        assert_eq!(t.points().len(), 4);
        // Vertices at σ = 0, 3, 7, 12, exactly.
        assert_eq!(t.point_at(0.0), p(0., 0., 0.));
        assert_eq!(t.point_at(3.0), p(3., 0., 0.));
        assert_eq!(t.point_at(7.0), p(3., 4., 0.));
        assert_eq!(t.point_at(12.0), p(0., 0., 0.));
        // Inside each segment.
        assert_eq!(t.point_at(1.5), p(1.5, 0., 0.));
        assert_eq!(t.point_at(4.0), p(3., 1., 0.));
        assert!(close(t.point_at(9.5), p(1.5, 2., 0.)));
        // Tangents: +x, +y, then (−3, −4)/5.
        let hyp = Vector3::new(-0.6, -0.8, 0.0);
        assert_eq!(t.tangent_at(1.0).into_inner(), Vector3::x());
        assert_eq!(t.tangent_at(5.0).into_inner(), Vector3::y());
        assert!(close_v(t.tangent_at(10.0).into_inner(), hyp));
        // At a vertex, the tangent of the segment starting there; at the end, the last one's.
        assert_eq!(t.tangent_at(0.0).into_inner(), Vector3::x());
        assert_eq!(t.tangent_at(3.0).into_inner(), Vector3::y());
        assert!(close_v(t.tangent_at(7.0).into_inner(), hyp));
        assert!(close_v(t.tangent_at(12.0).into_inner(), hyp));
        // Just before a vertex, still the incoming segment.
        assert_eq!(t.tangent_at(3.0 - 1e-9).into_inner(), Vector3::x());
        Ok(())
    }

    #[test]
    fn three_dimensional_3_4_5() -> Result<(), PathError> {
        // 5 m along (0, 3, 4), then 12 m along z.
        let path = CutPath::new(vec![p(1., 1., 1.), p(1., 4., 5.), p(1., 4., 17.)])?;
        assert_eq!(path.length(), 17.0);
        assert!(close_v(
            path.tangent_at(2.0).into_inner(),
            Vector3::new(0., 0.6, 0.8)
        ));
        assert!(close(path.point_at(2.5), p(1., 2.5, 3.)));
        assert_eq!(path.tangent_at(5.0).into_inner(), Vector3::z());
        let diag = CutPath::straight(p(0., 0., 0.), p(1., 2., 2.))?; // |(1,2,2)| = 3
        assert_eq!(diag.length(), 3.0);
        assert!(close_v(
            diag.velocity_at(1.0, 0.03),
            Vector3::new(0.01, 0.02, 0.02)
        ));
        Ok(())
    }

    #[test]
    fn square_of_half_a_metre() -> Result<(), PathError> {
        let sq = CutPath::new(vec![
            p(0., 0., 0.),
            p(0.5, 0., 0.),
            p(0.5, 0.5, 0.),
            p(0., 0.5, 0.),
            p(0., 0., 0.),
        ])?;
        assert_eq!(sq.length(), 2.0);
        let expected = [
            (0.25, p(0.25, 0., 0.), Vector3::x()),
            (0.5, p(0.5, 0., 0.), Vector3::y()),
            (0.75, p(0.5, 0.25, 0.), Vector3::y()),
            (1.25, p(0.25, 0.5, 0.), -Vector3::x()),
            (1.5, p(0., 0.5, 0.), -Vector3::y()),
            (1.75, p(0., 0.25, 0.), -Vector3::y()),
            (2.0, p(0., 0., 0.), -Vector3::y()),
        ];
        for (sigma, point, tangent) in expected {
            assert_eq!(sq.point_at(sigma), point, "σ = {sigma}");
            assert_eq!(sq.tangent_at(sigma).into_inner(), tangent, "σ = {sigma}");
        }
        let cmd = sq.command(1.25, 0.02);
        assert_eq!(
            cmd,
            MotionCommand {
                arc_length: 1.25,
                point: p(0.25, 0.5, 0.),
                tangent: Unit::new_unchecked(-Vector3::x()),
                speed: 0.02,
                velocity: Vector3::new(-0.02, 0., 0.),
            }
        );
        Ok(())
    }

    #[test]
    fn arc_length_is_clamped() -> Result<(), PathError> {
        let t = triangle()?;
        assert_eq!(t.point_at(-5.0), p(0., 0., 0.));
        assert_eq!(t.tangent_at(-5.0).into_inner(), Vector3::x());
        assert_eq!(t.point_at(f64::NEG_INFINITY), p(0., 0., 0.));
        assert_eq!(t.point_at(100.0), p(0., 0., 0.));
        assert_eq!(t.point_at(f64::INFINITY), p(0., 0., 0.));
        assert!(close_v(
            t.tangent_at(100.0).into_inner(),
            Vector3::new(-0.6, -0.8, 0.)
        ));
        assert_eq!(t.command(100.0, 0.01).arc_length, 12.0);
        assert_eq!(t.command(-1.0, 0.01).arc_length, 0.0);
        // NaN is taken as the start.
        assert_eq!(t.point_at(f64::NAN), p(0., 0., 0.));
        assert_eq!(t.tangent_at(f64::NAN).into_inner(), Vector3::x());
        assert_eq!(t.command(f64::NAN, 0.0).arc_length, 0.0);
        assert!(!t.is_finished(f64::NAN));
        assert!(!t.is_finished(11.999) && t.is_finished(12.0) && t.is_finished(f64::INFINITY));
        Ok(())
    }

    #[test]
    fn invalid_polylines_are_named() {
        let o = p(0., 0., 0.);
        let x = p(1., 0., 0.);
        assert_eq!(
            CutPath::new(vec![]),
            Err(PathError::TooFewPoints { count: 0 })
        );
        assert_eq!(
            CutPath::new(vec![x]),
            Err(PathError::TooFewPoints { count: 1 })
        );
        assert_eq!(
            CutPath::new(vec![o, x, x, o]),
            Err(PathError::ZeroLengthSegment { index: 1 })
        );
        assert_eq!(
            CutPath::straight(x, x),
            Err(PathError::ZeroLengthSegment { index: 0 })
        );
        assert_eq!(
            CutPath::new(vec![o, x, p(1., f64::NAN, 0.)]),
            Err(PathError::NonFinite { index: 2 })
        );
        assert_eq!(
            CutPath::new(vec![p(f64::INFINITY, 0., 0.), x]),
            Err(PathError::NonFinite { index: 0 })
        );
        // A non-finite point is reported before an earlier zero-length segment.
        assert_eq!(
            CutPath::new(vec![o, o, p(0., 0., f64::NEG_INFINITY)]),
            Err(PathError::NonFinite { index: 2 })
        );
        // A segment longer than f64::MAX, and a total length past it.
        assert_eq!(
            CutPath::straight(p(-1e308, 0., 0.), p(1e308, 0., 0.)),
            Err(PathError::LengthOverflow { index: 0 })
        );
        assert_eq!(
            CutPath::new(vec![p(0., 0., 0.), p(1e308, 0., 0.), p(1e308, 1e308, 0.)]),
            Err(PathError::LengthOverflow { index: 1 })
        );
        // Non-consecutive repeats are fine.
        assert!(CutPath::new(vec![o, x, o, x]).is_ok());
    }

    #[test]
    fn tiny_and_huge_segments_keep_unit_tangents() -> Result<(), PathError> {
        // A naive norm underflows to 0 here; the scaled one does not.
        let tiny = CutPath::straight(p(0., 0., 0.), p(3e-200, 4e-200, 0.))?;
        assert!((tiny.length() - 5e-200).abs() < 1e-212);
        assert!(close_v(
            tiny.tangent_at(0.0).into_inner(),
            Vector3::new(0.6, 0.8, 0.)
        ));
        let huge = CutPath::straight(p(0., 0., 0.), p(3e300, 4e300, 0.))?;
        assert!((huge.length() / 5e300 - 1.0).abs() < 1e-15);
        assert!(close_v(
            huge.tangent_at(1e300).into_inner(),
            Vector3::new(0.6, 0.8, 0.)
        ));
        Ok(())
    }
}

#[cfg(test)]
mod proptests {
    use super::*;
    use proptest::prelude::*;

    /// Polylines of 2–12 points in a 2 m cube (consecutive duplicates are filtered by `new`).
    fn polyline() -> impl Strategy<Value = Vec<Point3<f64>>> {
        proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 2..12).prop_map(|v| {
            v.into_iter()
                .map(|(x, y, z)| Point3::new(x, y, z))
                .collect()
        })
    }

    proptest! {
        #[test]
        fn positions_tangents_and_speeds_are_consistent(
            points in polyline(), a in -0.5..1.5f64, b in -0.5..1.5f64, speed in -1.0..1.0f64
        ) {
            let Ok(path) = CutPath::new(points.clone()) else { return Ok(()) };
            let total: f64 = points.windows(2).map(|w| match w {
                [p, q] => (q - p).norm(),
                _ => 0.0,
            }).sum();
            prop_assert!((path.length() - total).abs() <= 1e-12 * total.max(1.0));
            let (s1, s2) = (a.min(b) * path.length(), a.max(b) * path.length());
            // The arc between two positions is at least the chord.
            let chord = (path.point_at(s2) - path.point_at(s1)).norm();
            let arc = s2.clamp(0.0, path.length()) - s1.clamp(0.0, path.length());
            prop_assert!(chord <= arc + 1e-12);
            let t = path.tangent_at(s1);
            prop_assert!((t.norm() - 1.0).abs() < 1e-12);
            prop_assert!((path.velocity_at(s1, speed).norm() - speed.abs()).abs() < 1e-12);
            // Moving a little along the tangent lands on the path (away from vertices).
            let h = 1e-9;
            let ahead = path.point_at(s1 + h);
            let predicted = path.point_at(s1) + t.into_inner() * (ahead - path.point_at(s1)).norm();
            if (0.0..path.length() - h).contains(&s1) && path.tangent_at(s1 + h) == t {
                prop_assert!((ahead - predicted).norm() < 1e-12);
            }
        }

        #[test]
        fn vertices_are_hit_at_their_arc_lengths(points in polyline()) {
            let Ok(path) = CutPath::new(points.clone()) else { return Ok(()) };
            let mut sigma = 0.0;
            for (i, w) in points.windows(2).enumerate() {
                if let [p, q] = w {
                    prop_assert!((path.point_at(sigma) - p).norm() < 1e-12, "vertex {}", i);
                    sigma += (q - p).norm();
                }
            }
            // The end point exactly.
            prop_assert_eq!(Some(&path.point_at(path.length())), points.last());
        }
    }
}

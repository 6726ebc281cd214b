//! The column's grid: cells stretched geometrically away from the bed.

/// A cell-centred finite-volume grid on 0 ≤ y ≤ height (y measured from the column's bottom,
/// the bed's virtual wall), with cell thickness Δ_k = Δ₀ r^k.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Face heights, m: n + 1 values from 0 to the height.
    pub faces: Vec<f64>,
    /// Cell-centre heights, m: n values.
    pub centres: Vec<f64>,
}

impl Grid {
    /// `cells` cells over `height` (m) with stretching ratio `ratio` ≥ 1 between neighbours.
    pub fn stretched(height: f64, cells: usize, ratio: f64) -> Self {
        assert!(
            cells > 0 && height > 0.0 && ratio >= 1.0,
            "a grid needs cells, a height and a ratio ≥ 1"
        );
        let first = if ratio == 1.0 {
            height / cells as f64
        } else {
            height * (ratio - 1.0) / (ratio.powi(cells as i32) - 1.0)
        };
        let mut faces = Vec::with_capacity(cells + 1);
        faces.push(0.0);
        let mut width = first;
        for _ in 0..cells {
            let next = faces.last().unwrap() + width;
            faces.push(next);
            width *= ratio;
        }
        faces[cells] = height;
        Grid::from_faces(faces)
    }

    /// The grid with these face heights (m, increasing from 0): each centre midway between
    /// its faces.
    pub fn from_faces(faces: Vec<f64>) -> Self {
        let centres = faces.windows(2).map(|f| 0.5 * (f[0] + f[1])).collect();
        Grid { faces, centres }
    }

    /// A grid over `height` (m) whose first cell is `first` (m) thick and whose cells grow by
    /// `ratio` ≥ 1; the number of cells is the fewest that reach the height (the last cell
    /// is trimmed to end exactly there). Wall functions need the first cell centre in the log
    /// layer: for a rough bed, a first cell of about k_s.
    pub fn from_first_cell(height: f64, first: f64, ratio: f64) -> Self {
        assert!(
            first > 0.0 && first <= height && ratio >= 1.0,
            "first cell must be within the height"
        );
        let mut faces = vec![0.0];
        let mut width = first;
        while *faces.last().unwrap() < height * (1.0 - 1e-12) {
            let next = (faces.last().unwrap() + width).min(height);
            faces.push(next);
            width *= ratio;
        }
        let n = faces.len() - 1;
        // A sliver at the top would spoil the last face's gradient: merge it into its neighbour.
        if n >= 2 && faces[n] - faces[n - 1] < 0.5 * (faces[n - 1] - faces[n - 2]) {
            faces.remove(n - 1);
        }
        Grid::from_faces(faces)
    }

    /// A grid through a bed: uniform cells of `cell` (m) from the bed wall at 0 up to the
    /// first face at or above `bed_top` (m), then cells growing by `ratio` ≥ 1 from that size up
    /// to `height` (m), as [`Grid::from_first_cell`] grows them. Each grain then straddles a
    /// few cells of the bed, so that the fluid fraction of the cells follows the bed's layers.
    pub fn through_bed(bed_top: f64, cell: f64, height: f64, ratio: f64) -> Self {
        assert!(
            cell > 0.0 && bed_top >= 0.0 && height > bed_top + cell && ratio >= 1.0,
            "a grid through a bed needs a cell size and a height above the bed"
        );
        let layers = ((bed_top / cell).ceil() as usize).max(1);
        let mut faces: Vec<f64> = (0..=layers).map(|i| i as f64 * cell).collect();
        let bed = faces[layers];
        let above = Grid::from_first_cell(height - bed, (cell * ratio).min(height - bed), ratio);
        faces.extend(above.faces[1..].iter().map(|f| bed + f));
        *faces.last_mut().expect("faces") = height;
        Grid::from_faces(faces)
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The thickness of cell `i`, m.
    pub fn width(&self, i: usize) -> f64 {
        self.faces[i + 1] - self.faces[i]
    }

    /// The weight of cell `i` in the linear interpolation to the face between cells `i` and
    /// `i + 1`: (y_{i+1} − y_f)/(y_{i+1} − y_i), OpenFOAM's `linear` scheme.
    pub fn face_weight(&self, i: usize) -> f64 {
        (self.centres[i + 1] - self.faces[i + 1]) / (self.centres[i + 1] - self.centres[i])
    }

    /// The thickness of the cell at the bed, m.
    pub fn first_width(&self) -> f64 {
        self.width(0)
    }
}

/// The two cells whose centres (ascending, m) bracket height `y` and the weight of the upper
/// one, for linear interpolation between cell centres (`v[i] + w (v[j] − v[i])`, [`lerp`]):
/// none below the first centre, the top cell alone (weight 0) from the top centre up. The one
/// rule by which the column, the profile a grain sees and the cross-check read cell values at
/// a height.
pub fn bracket(centres: &[f64], y: f64) -> Option<(usize, usize, f64)> {
    let n = centres.len();
    if y < centres[0] {
        None
    } else if y >= centres[n - 1] {
        Some((n - 1, n - 1, 0.0))
    } else {
        let i = centres.partition_point(|&c| c <= y) - 1;
        Some((i, i + 1, (y - centres[i]) / (centres[i + 1] - centres[i])))
    }
}

/// `v[i] + w (v[j] − v[i])`: the value [`bracket`]'s cells and weight give.
pub fn lerp(v: &[f64], (i, j, w): (usize, usize, f64)) -> f64 {
    v[i] + w * (v[j] - v[i])
}

#[cfg(test)]
mod tests {
    /// Interpolation between centres: none below the first, linear between, the top value
    /// from the top centre up, exact at the centres.
    #[test]
    fn bracket_interpolates_between_centres_and_holds_the_top() {
        let (c, v) = ([0.01, 0.03, 0.07], [1.0, 3.0, 5.0]);
        assert_eq!(bracket(&c, 0.005), None);
        assert_eq!(lerp(&v, bracket(&c, 0.01).unwrap()), 1.0);
        assert!((lerp(&v, bracket(&c, 0.02).unwrap()) - 2.0).abs() < 1e-15);
        assert!((lerp(&v, bracket(&c, 0.06).unwrap()) - 4.5).abs() < 1e-15);
        assert_eq!(lerp(&v, bracket(&c, 0.07).unwrap()), 5.0);
        assert_eq!(bracket(&c, 0.2), Some((2, 2, 0.0)));
    }

    use super::*;

    #[test]
    fn stretched_grid_spans_the_height_with_the_ratio() {
        let g = Grid::stretched(0.1, 80, 1.05);
        assert_eq!(g.len(), 80);
        assert!((g.faces[80] - 0.1).abs() < 1e-15);
        for i in 1..79 {
            assert!((g.width(i) / g.width(i - 1) - 1.05).abs() < 1e-9);
        }
        assert!(g.centres.windows(2).all(|c| c[1] > c[0]));
    }

    #[test]
    fn grid_from_first_cell_keeps_the_first_cell_and_ends_at_the_height() {
        let g = Grid::from_first_cell(0.1, 0.0102, 1.05);
        assert!((g.first_width() - 0.0102).abs() < 1e-15);
        assert!((g.faces[g.len()] - 0.1).abs() < 1e-15);
        let last = g.width(g.len() - 1);
        assert!(last >= 0.5 * g.width(g.len() - 2), "sliver at the top: {last}");
    }

    #[test]
    fn grid_through_a_bed_is_uniform_in_the_bed_and_grows_above() {
        let g = Grid::through_bed(0.0301, 0.0025, 0.13, 1.1);
        let layers = 13; // 13 × 2.5 mm = 32.5 mm ≥ 30.1 mm
        for i in 0..layers {
            assert!((g.width(i) - 0.0025).abs() < 1e-15, "cell {i}: {}", g.width(i));
        }
        assert!((g.width(layers) / 0.0025 - 1.1).abs() < 1e-9);
        assert!(g.faces.windows(2).all(|f| f[1] > f[0]));
        assert!((g.faces[g.len()] - 0.13).abs() < 1e-15);
    }
}

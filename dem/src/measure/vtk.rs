//! Particle snapshots as VTK XML PolyData (.vtp, ASCII), written by kiln
//! itself, with a .pvd collection that ParaView opens as a time series.
//! In ParaView: open snapshots.pvd, then Glyph (sphere, scale by `radius`,
//! scale factor 2) and colour by `species`.

use std::fmt::Write;

use crate::state::Particles;

/// The .vtp text of the particles (in tag order).
pub fn polydata(p: &Particles, t_s: f64) -> String {
    let n = p.len();
    let mut by_tag: Vec<usize> = (0..n).collect();
    by_tag.sort_by_key(|&i| p.tag[i]);
    let mut s = String::with_capacity(n * 160 + 2000);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n",
    );
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{t_s:e}</DataArray></FieldData>"
    );
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for &i in &by_tag {
        let x = p.pos[i];
        let _ = writeln!(s, "{:e} {:e} {:e}", x[0], x[1], x[2]);
    }
    s.push_str("</DataArray>\n</Points>\n");
    s.push_str("<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for k in 0..n {
        let _ = write!(s, "{k} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for k in 1..=n {
        let _ = write!(s, "{k} ");
    }
    s.push_str("\n</DataArray>\n</Verts>\n");
    s.push_str("<PointData Scalars=\"species\">\n");
    s.push_str("<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n");
    for &i in &by_tag {
        let _ = write!(s, "{} ", p.tag[i]);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int32\" Name=\"species\" format=\"ascii\">\n");
    for &i in &by_tag {
        let _ = write!(s, "{} ", p.species[i]);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n");
    for &i in &by_tag {
        let _ = write!(s, "{:e} ", p.radius[i]);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for &i in &by_tag {
        let v = p.vel[i];
        let _ = writeln!(s, "{:e} {:e} {:e}", v[0], v[1], v[2]);
    }
    s.push_str("</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    s
}

/// The .pvd collection of (time, file) snapshots.
pub fn collection(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in entries {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

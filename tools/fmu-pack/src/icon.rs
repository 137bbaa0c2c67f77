//! `model.png`, the icon FMI tools show on the FMU's block: an electromechanical actuator
//! (motor housing and gearbox, ram) driving a hinged control surface, with a fault mark.
//! Drawn in code (tiny-skia) so the archive stays reproducible and the icon needs no
//! binary file in the repository; `fault` adds the red warning triangle, which the monitor
//! (the fault-free model) does not carry.

use anyhow::{Context, Result};
use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// Side of the square icon, in pixels.
pub const SIZE: u32 = 256;

fn paint(r: u8, g: u8, b: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(r, g, b, 255));
    p.anti_alias = true;
    p
}

fn stroke(width: f32) -> Stroke {
    Stroke { width, line_cap: LineCap::Round, line_join: LineJoin::Round, ..Stroke::default() }
}

fn rounded_rect(x: f32, y: f32, w: f32, h: f32, r: f32) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    pb.move_to(x + r, y);
    pb.line_to(x + w - r, y);
    pb.quad_to(x + w, y, x + w, y + r);
    pb.line_to(x + w, y + h - r);
    pb.quad_to(x + w, y + h, x + w - r, y + h);
    pb.line_to(x + r, y + h);
    pb.quad_to(x, y + h, x, y + h - r);
    pb.line_to(x, y + r);
    pb.quad_to(x, y, x + r, y);
    pb.close();
    pb.finish()
}

/// The icon as PNG bytes.
pub fn model_png(fault: bool) -> Result<Vec<u8>> {
    let mut px = Pixmap::new(SIZE, SIZE).context("allocating the icon")?;
    let id = Transform::identity();
    let outline = paint(40, 48, 60);

    // Background: a light rounded tile, so the icon reads on dark and light tool themes.
    let tile = rounded_rect(4.0, 4.0, 248.0, 248.0, 28.0).context("tile path")?;
    px.fill_path(&tile, &paint(236, 241, 247), FillRule::Winding, id, None);
    px.stroke_path(&tile, &paint(150, 165, 185), &stroke(4.0), id, None);

    // Control surface: a wing section (fixed part) and the hinged flap, deflected down.
    let mut wing = PathBuilder::new();
    wing.move_to(120.0, 70.0);
    wing.quad_to(150.0, 52.0, 186.0, 62.0);
    wing.line_to(186.0, 92.0);
    wing.quad_to(150.0, 96.0, 120.0, 84.0);
    wing.close();
    let wing = wing.finish().context("wing path")?;
    px.fill_path(&wing, &paint(120, 140, 165), FillRule::Winding, id, None);
    px.stroke_path(&wing, &outline, &stroke(3.0), id, None);
    let mut flap = PathBuilder::new();
    flap.move_to(190.0, 64.0);
    flap.line_to(238.0, 128.0);
    flap.line_to(228.0, 134.0);
    flap.line_to(190.0, 92.0);
    flap.close();
    let flap = flap.finish().context("flap path")?;
    px.fill_path(&flap, &paint(40, 110, 200), FillRule::Winding, id, None);
    px.stroke_path(&flap, &outline, &stroke(3.0), id, None);
    let hinge = PathBuilder::from_circle(190.0, 78.0, 7.0).context("hinge path")?;
    px.fill_path(&hinge, &paint(250, 250, 250), FillRule::Winding, id, None);
    px.stroke_path(&hinge, &outline, &stroke(3.0), id, None);

    // Ram from the gearbox to the flap's horn.
    let mut ram = PathBuilder::new();
    ram.move_to(112.0, 168.0);
    ram.line_to(206.0, 120.0);
    let ram = ram.finish().context("ram path")?;
    px.stroke_path(&ram, &outline, &stroke(12.0), id, None);
    px.stroke_path(&ram, &paint(190, 196, 205), &stroke(6.0), id, None);

    // Motor housing with cooling fins, and the gearbox in front of it.
    let motor = rounded_rect(24.0, 150.0, 80.0, 62.0, 10.0).context("motor path")?;
    px.fill_path(&motor, &paint(70, 80, 95), FillRule::Winding, id, None);
    for i in 0..4 {
        let x = 36.0 + 16.0 * i as f32;
        if let Some(r) = Rect::from_xywh(x, 156.0, 5.0, 50.0) {
            px.fill_rect(r, &paint(110, 122, 140), id, None);
        }
    }
    let gearbox = rounded_rect(98.0, 156.0, 34.0, 50.0, 6.0).context("gearbox path")?;
    px.fill_path(&gearbox, &paint(150, 160, 175), FillRule::Winding, id, None);
    px.stroke_path(&gearbox, &outline, &stroke(3.0), id, None);
    px.stroke_path(&motor, &outline, &stroke(3.0), id, None);

    // Mounting to structure.
    let mut ground = PathBuilder::new();
    ground.move_to(20.0, 222.0);
    ground.line_to(140.0, 222.0);
    let ground = ground.finish().context("ground path")?;
    px.stroke_path(&ground, &outline, &stroke(5.0), id, None);

    if fault {
        // Warning triangle at the lower right: a fault is being carried.
        let mut tri = PathBuilder::new();
        tri.move_to(196.0, 150.0);
        tri.line_to(240.0, 228.0);
        tri.line_to(152.0, 228.0);
        tri.close();
        let tri = tri.finish().context("triangle path")?;
        px.fill_path(&tri, &paint(250, 200, 40), FillRule::Winding, id, None);
        px.stroke_path(&tri, &paint(200, 30, 30), &stroke(7.0), id, None);
        let mut bar = PathBuilder::new();
        bar.move_to(196.0, 176.0);
        bar.line_to(196.0, 204.0);
        let bar = bar.finish().context("bar path")?;
        px.stroke_path(&bar, &paint(40, 20, 20), &stroke(8.0), id, None);
        let dot = PathBuilder::from_circle(196.0, 217.0, 4.5).context("dot path")?;
        px.fill_path(&dot, &paint(40, 20, 20), FillRule::Winding, id, None);
    } else {
        // Check mark at the lower right: the fault-free monitor model.
        let badge = PathBuilder::from_circle(200.0, 196.0, 34.0).context("badge path")?;
        px.fill_path(&badge, &paint(40, 160, 90), FillRule::Winding, id, None);
        let mut tick = PathBuilder::new();
        tick.move_to(184.0, 196.0);
        tick.line_to(196.0, 208.0);
        tick.line_to(218.0, 182.0);
        let tick = tick.finish().context("tick path")?;
        px.stroke_path(&tick, &paint(255, 255, 255), &stroke(8.0), id, None);
    }
    px.encode_png().context("encoding model.png")
}

#[cfg(test)]
mod tests {
    #[test]
    fn icons_are_square_pngs_reproducible_and_distinct() {
        let a = super::model_png(true).unwrap();
        assert_eq!(&a[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: width and height, big-endian, at bytes 16..24.
        assert_eq!(&a[16..24], &[0, 0, 1, 0, 0, 0, 1, 0]);
        assert_eq!(a, super::model_png(true).unwrap(), "the icon must be byte-identical from run to run");
        assert_ne!(a, super::model_png(false).unwrap());
    }
}

//! Label placement: each label goes where its box (an estimate of the text's extent) stays
//! inside the plot area and overlaps no label placed before it and no marker, trying positions
//! around its anchor at growing distances (a leader line joins a label set off from its anchor).
//! A label that finds no such place becomes a number beside its anchor, and the text goes to a
//! key; a number that finds no place either is put at the free place nearest its anchor
//! anywhere in the area, with a leader line.

/// A box in pixels: top-left corner, width and height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelBox {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl LabelBox {
    /// Whether the two boxes share interior points.
    pub fn overlaps(&self, o: &LabelBox) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }

    /// Whether `self` lies inside `area`.
    pub fn inside(&self, area: &LabelBox) -> bool {
        self.x >= area.x
            && self.y >= area.y
            && self.x + self.w <= area.x + area.w
            && self.y + self.h <= area.y + area.h
    }

    /// A square of side `2 half` centred on `p`.
    pub fn around(p: [f64; 2], half: f64) -> LabelBox {
        LabelBox {
            x: p[0] - half,
            y: p[1] - half,
            w: 2.0 * half,
            h: 2.0 * half,
        }
    }
}

/// The extent of `text` at `size` px in a sans-serif font, an upper estimate (0.62 em per
/// character, 1.25 em high).
pub fn text_box_size(text: &str, size: f64) -> [f64; 2] {
    [text.chars().count() as f64 * 0.62 * size + 2.0, 1.25 * size]
}

/// A label to place.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// What it labels, px.
    pub anchor: [f64; 2],
    pub text: String,
    /// Font size, px.
    pub size: f64,
}

/// A placed label.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// The text shown: the label's, or its number when it went to the key.
    pub shown: String,
    /// `Some(n)` when the text went to the key as number n (from 1).
    pub key: Option<usize>,
    pub bbox: LabelBox,
    /// The anchor, when the label is set off far enough to need a leader line.
    pub leader: Option<[f64; 2]>,
}

/// Offsets from the anchor tried, px, nearest first.
const DISTANCES: [f64; 7] = [6.0, 14.0, 26.0, 42.0, 64.0, 92.0, 130.0];

/// Boxes of size `wh` around `anchor` at distance `d`: right, above-right, above, above-left,
/// left, below-left, below, below-right.
fn candidates(anchor: [f64; 2], wh: [f64; 2], d: f64) -> [LabelBox; 8] {
    let [w, h] = wh;
    let [x, y] = anchor;
    let s = d * std::f64::consts::FRAC_1_SQRT_2;
    let at = |x: f64, y: f64| LabelBox { x, y, w, h };
    [
        at(x + d, y - h / 2.0),
        at(x + s, y - s - h),
        at(x - w / 2.0, y - d - h),
        at(x - s - w, y - s - h),
        at(x - d - w, y - h / 2.0),
        at(x - s - w, y + s),
        at(x - w / 2.0, y + d),
        at(x + s, y + s),
    ]
}

/// The first free place for a box of size `wh` near `anchor`.
fn find(anchor: [f64; 2], wh: [f64; 2], area: &LabelBox, taken: &[LabelBox]) -> Option<LabelBox> {
    DISTANCES
        .iter()
        .flat_map(|d| candidates(anchor, wh, *d))
        .find(|b| b.inside(area) && !taken.iter().any(|t| t.overlaps(b)))
}

/// The free place nearest `anchor` on a grid over the whole area, if any.
fn anywhere(
    anchor: [f64; 2],
    wh: [f64; 2],
    area: &LabelBox,
    taken: &[LabelBox],
) -> Option<LabelBox> {
    let step = 8.0;
    let nx = ((area.w - wh[0]) / step).floor().max(-1.0) as i64;
    let ny = ((area.h - wh[1]) / step).floor().max(-1.0) as i64;
    let mut best: Option<(f64, LabelBox)> = None;
    for i in 0..=nx {
        for j in 0..=ny {
            let b = LabelBox {
                x: area.x + i as f64 * step,
                y: area.y + j as f64 * step,
                w: wh[0],
                h: wh[1],
            };
            if taken.iter().any(|t| t.overlaps(&b)) {
                continue;
            }
            let c = [b.x + b.w / 2.0, b.y + b.h / 2.0];
            let d = (c[0] - anchor[0]).hypot(c[1] - anchor[1]);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, b));
            }
        }
    }
    best.map(|(_, b)| b)
}

/// Places `labels` in order inside `area`, clear of each other and of `markers`. Every placed
/// box lies inside the area and overlaps no other placed box nor any marker, unless the area
/// has no room left at all (then the number sits on its anchor).
pub fn place(labels: &[Label], area: &LabelBox, markers: &[LabelBox]) -> Vec<Placed> {
    let mut taken: Vec<LabelBox> = markers.to_vec();
    let mut out = Vec::with_capacity(labels.len());
    let mut keys = 0;
    for label in labels {
        let wh = text_box_size(&label.text, label.size);
        let far = |b: &LabelBox| {
            let dx = (b.x - label.anchor[0])
                .max(label.anchor[0] - (b.x + b.w))
                .max(0.0);
            let dy = (b.y - label.anchor[1])
                .max(label.anchor[1] - (b.y + b.h))
                .max(0.0);
            dx.hypot(dy) > 10.0
        };
        if let Some(b) = find(label.anchor, wh, area, &taken) {
            taken.push(b);
            out.push(Placed {
                shown: label.text.clone(),
                key: None,
                leader: far(&b).then_some(label.anchor),
                bbox: b,
            });
            continue;
        }
        keys += 1;
        let shown = keys.to_string();
        let wh = text_box_size(&shown, label.size);
        let b = find(label.anchor, wh, area, &taken)
            .or_else(|| anywhere(label.anchor, wh, area, &taken))
            .unwrap_or(LabelBox {
                x: label.anchor[0],
                y: label.anchor[1],
                w: wh[0],
                h: wh[1],
            });
        taken.push(b);
        out.push(Placed {
            shown,
            key: Some(keys),
            leader: far(&b).then_some(label.anchor),
            bbox: b,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_on_one_point_do_not_overlap_and_stay_inside() {
        let area = LabelBox {
            x: 0.0,
            y: 0.0,
            w: 300.0,
            h: 200.0,
        };
        let labels: Vec<Label> = (0..30)
            .map(|i| Label {
                anchor: [295.0, 5.0 + (i % 3) as f64],
                text: format!("behaviour_{i} -> behaviour_{}", i + 1),
                size: 10.0,
            })
            .collect();
        let marker = LabelBox::around([295.0, 5.0], 5.0);
        let placed = place(&labels, &area, &[marker]);
        assert_eq!(placed.len(), 30);
        for (i, a) in placed.iter().enumerate() {
            assert!(a.bbox.inside(&area), "{a:?}");
            assert!(!a.bbox.overlaps(&marker), "{a:?}");
            for b in &placed[i + 1..] {
                assert!(!a.bbox.overlaps(&b.bbox), "{a:?} {b:?}");
            }
        }
        assert!(placed.iter().any(|p| p.key.is_some()), "some go to the key");
    }
}

"""The fingertip from the finger's silhouette against the predicted empty screen.

When the displayed image is known, the screen model predicts what the camera would see without a
finger, so every pixel the finger (or its mirror image in the glass) covers is a change from that
prediction, whatever the finger's shade or nail colour. Where the content behind it has the
finger's colour there is no change, but the finger still hides that content's edges, and the rows
between two hidden edges are filled in, as are the holes it leaves inside the finger. Row by row
inside the finger's border crossing, the changed pixels form the finger's silhouette (its waists
are looked for without specks of noise, runs of a pixel or two): constant width, then the rounded
cap narrowing to the contact point, then (for a touch) the mirror's cap widening again right under
it. The tip is that waist: the first row where the width falls below `waist_ratio` of the finger's
width and reaches its minimum before it widens again (by `rise_ratio`, or by `soft_rise_ratio` when
the cap above gives a w² line: a mirror mostly hidden by bright content), reached gradually (a band
of content of the finger's colour behind it makes an abrupt dip instead) and where a touching
finger that wide could end (the caller's `width_ratio`). Near a round cap the chord width w obeys
w² ∝ (v_tip − v), so the tip row is refined to a fraction of a pixel by a line fitted to w² over
the cap's lower rows (over their first run alone when the widths break off and come back lower
down: prediction errors under the tip). Under a touching tip the mirror changes the screen; under a
hovering one the unchanged screen shows through a gap: the change right under the tip over that
beside the finger (`mirror_contrast`) tells touch from hover. A tip just under the border has its
cap above it: the finger is then as wide as its border crossing, and when only the cap's last rows
show under the border, the mirror's return close below tells a touch from a finger hovering beyond
the screen's edge.
A dark cap's underside changes the view less than the finger's sides: fainter changes joined
to the silhouette continue it down to a waist below, when they still make a cap there. A cap
over content of its colour may still be darker than that content's own light (the prediction
without the black screen's, which holds the room's reflection): no mirror darkens the screen so
far, so such pixels ending in a cap under the tip found are the cap (`_covered_end`).

The modules, in the order a frame meets them: `changes` (the change from the prediction), `mask`
(the silhouette and its widths), `cap` (waists and the w² line), `waist` (the first waist a
touching finger could end at), `faint` and `hidden` (a cap followed on past the silhouette's
end), `tip` (`silhouette_tip` and the mirror test); `params` holds the thresholds. Their
underscored names are this package's own; `__all__` below is its public surface.
"""

from hapticchat.touch.best.silhouette.changes import change_map
from hapticchat.touch.best.silhouette.params import SilhouetteParams, SilhouetteTip, WidthRatio
from hapticchat.touch.best.silhouette.tip import silhouette_tip

__all__ = ["SilhouetteParams", "SilhouetteTip", "WidthRatio", "change_map", "silhouette_tip"]

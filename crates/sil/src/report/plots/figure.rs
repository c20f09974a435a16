//! The paper's figures: which exist, their files and captions.

/// One of the paper's figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// Fig. 3: x–y trajectories over the terrain map, with the reference path.
    Trajectory,
    /// Fig. 4: pose errors e_x, e_y vs t.
    PositionErrors,
    /// Fig. 5: heading error e_θ vs t.
    HeadingError,
    /// Fig. 6: applied wheel torques vs t.
    Torques,
    /// Fig. 7: wheel speeds and their references vs t.
    WheelSpeeds,
    /// Fig. 8: distance to the reference point vs t (log scale).
    Deviation,
    /// Fig. 9: sliding variables s = w − w_d vs t.
    SlidingSurfaces,
    /// Fig. 10: true disturbance and NDO estimate vs t (observer controllers only).
    Observer,
    /// Fig. 11: disturbance per wheel and the terrain region over time.
    DisturbanceTerrain,
}

impl Figure {
    /// All figures, in paper order.
    pub const ALL: [Figure; 9] = [
        Figure::Trajectory,
        Figure::PositionErrors,
        Figure::HeadingError,
        Figure::Torques,
        Figure::WheelSpeeds,
        Figure::Deviation,
        Figure::SlidingSurfaces,
        Figure::Observer,
        Figure::DisturbanceTerrain,
    ];

    /// SVG file name.
    pub fn file_name(self) -> &'static str {
        match self {
            Figure::Trajectory => "fig03_trajectory.svg",
            Figure::PositionErrors => "fig04_position_errors.svg",
            Figure::HeadingError => "fig05_heading_error.svg",
            Figure::Torques => "fig06_torques.svg",
            Figure::WheelSpeeds => "fig07_wheel_speeds.svg",
            Figure::Deviation => "fig08_deviation.svg",
            Figure::SlidingSurfaces => "fig09_sliding_surfaces.svg",
            Figure::Observer => "fig10_observer.svg",
            Figure::DisturbanceTerrain => "fig11_disturbance_terrain.svg",
        }
    }

    /// Caption, with the paper figure it corresponds to.
    pub fn caption(self) -> &'static str {
        match self {
            Figure::Trajectory => "Fig. 3 — Trajectory tracking over the terrain map",
            Figure::PositionErrors => "Fig. 4 — Position errors e_x, e_y",
            Figure::HeadingError => "Fig. 5 — Heading error e_θ",
            Figure::Torques => "Fig. 6 — Wheel torques (applied)",
            Figure::WheelSpeeds => "Fig. 7 — Wheel speeds and references",
            Figure::Deviation => "Fig. 8 — Trajectory deviation",
            Figure::SlidingSurfaces => "Fig. 9 — Sliding variables s = w − w_d",
            Figure::Observer => "Fig. 10 — Lumped disturbance d and NDO estimate d̂",
            Figure::DisturbanceTerrain => "Fig. 11 — Disturbance and terrain region over time",
        }
    }
}

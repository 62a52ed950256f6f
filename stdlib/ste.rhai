//! Static transmission error studies built from `pair.ste(...)`.
//!
//! ```rhai
//! import "std/ste" as ste;
//! let relief = ste::long_tip_relief(pair, 8*um);
//! ste::harris_map(pair, [25*Nm, 50*Nm, 100*Nm, 150*Nm, 200*Nm], [0*um, 4*um, 8*um], #{}).save("harris.svg");
//! ```

/// Long linear tip relief on both gears (map for `ste(#{ pinion: …, wheel: … })`): each starts
/// at the other gear's end of single-tooth contact, i.e. one base pitch inside the path of
/// contact, with the relief `amount` (a length) at the tip.
fn long_tip_relief(pair, amount) {
    // Roll angle = roll length / base radius (radians).
    let s1 = (pair.contact_start + pair.base_pitch) / pair.pinion.base_radius * rad;
    let s2 = (pair.line_of_action - (pair.contact_end - pair.base_pitch)) / pair.wheel.base_radius * rad;
    #{
        pinion: #{ tip_relief: #{ amount: amount, start_roll_angle: s1 } },
        wheel:  #{ tip_relief: #{ amount: amount, start_roll_angle: s2 } }
    }
}

/// Harris map: STE peak to peak (µm) against torque for each tip-relief amount (a length), as a
/// plot; `opts` are passed on to `ste` (e.g. #{ slices: 20 }).
fn harris_map(pair, torques, reliefs, opts) {
    let curves = [];
    for amount in reliefs {
        let ptp = [];
        for t in torques {
            let o = opts;
            o.torque = t;
            if amount > 0.0 {
                o += long_tip_relief(pair, amount);
            }
            ptp.push(pair.ste(o).ptp / um);
        }
        curves.push(series(torques, ptp, #{ name: `relief ${fmt(amount / um)} µm`, unit: "µm",
                                            x_name: "torque", x_unit: "N·m" }));
    }
    plot(curves, #{ title: "Harris map: STE peak to peak against load", y_label: "STE peak to peak (µm)" })
}

//! The element–plane contacts: each listed element against each listed plane, by the law's
//! mirror law and, with wall friction, the spring (docs/model.md §5).

use nalgebra::Vector2;

use super::super::fault::Fault;
use super::super::medium::Medium;
use super::super::planes::{PlaneContact, INWARD, PISTON, WALL_NAMES};
use crate::contact::model::ContactModel;
use crate::contact::wall::WallSlip;

/// Every element–plane contact `walls` names, in (element, plane) order.
pub(super) fn wall_pass<M: ContactModel>(
    medium: &mut Medium,
    model: &M,
    width: f64,
    walls: &[(u32, u8)],
    dt: Option<f64>,
    safe_approach: f64,
) -> Result<(), Fault> {
    for &(k, wall) in walls {
        wall_force(
            medium,
            model,
            width,
            k as usize,
            wall as usize,
            dt,
            safe_approach,
        )?;
    }
    Ok(())
}

fn wall_force<M: ContactModel>(
    medium: &mut Medium,
    model: &M,
    width: f64,
    k: usize,
    wall: usize,
    dt: Option<f64>,
    safe_approach: f64,
) -> Result<(), Fault> {
    let body = if M::POLY {
        medium.elements.body(k)
    } else {
        None
    };
    let radius = model.radius_of(body);
    let distance = medium.wall_distances(width, k)[wall];
    let shear = if M::WALL_FRICTION {
        medium.wall_shear[k][wall]
    } else {
        0.0
    };
    if distance >= radius && shear == 0.0 {
        return Ok(());
    }
    if radius - distance > safe_approach {
        return Err(medium.overlap(
            format!("element {k} and the {}", WALL_NAMES[wall]),
            radius - distance,
            radius,
        ));
    }
    let inward = Vector2::new(INWARD[wall][0], INWARD[wall][1]);
    let e = &medium.elements;
    let slip = dt.filter(|_| M::WALL_FRICTION).map(|dt| {
        let velocity = Vector2::new(e.vx[k], e.vy[k]);
        let mut closing = velocity.dot(&inward);
        if wall == PISTON {
            closing += medium.piston.velocity;
        }
        WallSlip {
            velocity,
            spin: e.spin[k],
            mid_distance: distance - closing * 0.5 * dt,
            dt,
        }
    });
    let out = model.wall(inward, distance, shear, slip, body);
    medium.plane_contacts.push(PlaneContact {
        element: k as u32,
        wall: wall as u8,
        distance,
        force: [out.force.x, out.force.y],
    });
    if M::WALL_FRICTION {
        medium.wall_shear[k][wall] = out.shear_force;
        medium.accounts.friction += out.friction_dissipation;
    }
    let e = &mut medium.elements;
    e.fx[k] += out.force.x;
    e.fy[k] += out.force.y;
    if M::WALL_FRICTION {
        e.torque[k] += out.torque;
    }
    if wall == PISTON {
        medium.piston.reaction -= out.force.y;
    }
    Ok(())
}

//! Nested structures and the guarantee that comes with them. A structure
//! nests another when it holds every state of it (TiTeTh holds TiTe and TiTh,
//! every structure holds Ti): the smaller one is a limit of the bigger (a
//! vanishing envelope capacity, a heater node merged into the air, a thermal
//! mass behind an infinite resistance), so the bigger one's maximum
//! likelihood can be no lower. [`fit_nested`] fits the structures in nesting
//! order, starts each one also at the embedded optimum of every structure it
//! nests ([`embed`]) and, once fitted, at the optima its own optimum points
//! to (the noise split the other way, TiTmTe's masses exchanged), and
//! searches on (within [`EXTRA_ROUNDS`]) or flags [`Flag::BelowNested`] where
//! the guarantee still fails.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use crate::data::{DataError, ZoneData};
use crate::estimate::{conclude, search, Estimate, Flag, Search, Settings};
use crate::model::ZoneModel;

/// `ln L` a bigger structure may fall short of a nested one's before it counts as a miss.
pub const TOLERANCE: f64 = 1e-3;

/// Extra rounds of fresh Latin-hypercube starts (as many as [`Settings::starts`]
/// each, another seed) for a structure below one it nests: the search budget.
pub const EXTRA_ROUNDS: u64 = 2;

/// Rounds of [`alternatives`] at most, each from the best so far.
const ALTERNATIVE_ROUNDS: usize = 3;

/// Time constant of an embedded quasi-static node (a collapsed envelope or
/// heater), as a share of the sampling time: fast enough that the samples
/// cannot tell it from the smaller structure.
const FAST: f64 = 0.01;

/// Whether `big` nests `small`: it holds every state of `small`, and more;
/// or the same states and every parameter of `small`, and more (TiTeThTsAe's
/// envelope aperture `Ae` on TiTeThTs, which is its limit `Ae = 0`).
pub fn nests(big: &ZoneModel, small: &ZoneModel) -> bool {
    let (b, s) = (big.network.states(), small.network.states());
    let more_states = b.len() > s.len() && s.iter().all(|x| b.contains(x));
    let (bp, sp) = (big.network.parameters(), small.network.parameters());
    let more_parameters = b.len() == s.len()
        && s.iter().all(|x| b.contains(x))
        && bp.len() > sp.len()
        && sp.iter().all(|x| bp.contains(x));
    more_states || more_parameters
}

/// A parameter vector of `big` under which it behaves as `small` does under
/// `theta`, or as close as the limits allow: the shared parameters copied, an
/// extra envelope `Te` with `Rie = Rea = Ria / 2` and a capacity so small that
/// it follows at once, an extra heater `Th` the same between the heating and
/// the air, an extra mass `Tm` behind its resistance's upper bound. The extra
/// states start at their quasi-steady value and with the least process noise
/// of their start range.
pub fn embed(small: &ZoneModel, theta: &[f64], big: &ZoneModel, data: &ZoneData) -> Vec<f64> {
    let small_names = small.names();
    let get = |name: &str| small_names.iter().position(|n| n == name).map(|i| theta[i]);
    let names = big.names();
    let mut values: Vec<f64> = big
        .specs
        .iter()
        .map(|s| s.fixed.unwrap_or_else(|| s.from_free(s.start_at(0.5))))
        .collect();
    for (v, name) in values.iter_mut().zip(&names) {
        if let Some(x) = get(name) {
            *v = x;
        }
    }
    let ts = data.ts;
    let extra: Vec<&String> = big
        .network
        .states()
        .iter()
        .filter(|s| !small.network.states().contains(s))
        .collect();
    for state in &extra {
        match state.as_str() {
            "Te" => {
                if let Some(ria) = get("Ria") {
                    set(&mut values, big, "Rie", ria / 2.0);
                    set(&mut values, big, "Rea", ria / 2.0);
                    // Rie parallel to Rea is Ria / 4.
                    set(&mut values, big, "Ce", FAST * ts / (ria / 4.0));
                }
            }
            "Th" => match get("Rhm") {
                Some(rhm) => {
                    set(&mut values, big, "Rhm", rhm / 2.0);
                    set(&mut values, big, "Rih", rhm / 2.0);
                    set(&mut values, big, "Ch", FAST * ts / (rhm / 4.0));
                }
                None => {
                    let ch = small_node(big, "Ch", get("Ci"));
                    set(&mut values, big, "Ch", ch);
                    set(&mut values, big, "Rih", FAST * ts / ch);
                }
            },
            "Ts" => {
                // A sensor that follows the air within a share of a sample.
                let cs = small_node(big, "Cs", get("Ci"));
                set(&mut values, big, "Cs", cs);
                set(&mut values, big, "Ris", FAST * ts / cs);
            }
            "Tm" => {
                if let Some(spec) = big.specs.iter().find(|s| s.name == "Rim") {
                    set(&mut values, big, "Rim", spec.upper);
                }
                if let Some(ci) = get("Ci") {
                    set(&mut values, big, "Cm", ci);
                }
            }
            _ => {}
        }
        if let Some(spec) = big
            .specs
            .iter()
            .find(|s| s.name == format!("sigma_{state}"))
        {
            set(
                &mut values,
                big,
                &format!("sigma_{state}"),
                spec.start_range.0,
            );
        }
    }
    // An extra solar aperture (`Ae`) shut: the smaller structure has none.
    for spec in big.specs.iter().filter(|s| s.name.starts_with('A')) {
        if get(&spec.name).is_none() {
            let shut = spec.lower + 1e-6 * (spec.upper - spec.lower);
            set(&mut values, big, &spec.name.clone(), shut);
        }
    }
    let quasi = quasi_steady(big, &values, data, &extra);
    for (state, x) in extra.iter().zip(quasi) {
        set(&mut values, big, &format!("x0_{state}"), x);
    }
    values
}

/// The capacity of an embedded node that follows the air (a collapsed heater
/// or sensor): a share [`SMALL_NODE`] of the air's `Ci`, inside the node's
/// bounds. Not the bound itself: at 1e-6 of the capacity scale the start sat
/// so deep in the bounded log's saturation that the warm-started TiTeTh fit
/// took half as long again to leave it (`cargo bench -p fsid-identify --bench estimator`).
fn small_node(big: &ZoneModel, name: &str, ci: Option<f64>) -> f64 {
    let Some(spec) = big.specs.iter().find(|s| s.name == name) else {
        return 1e4;
    };
    let wanted = ci.map_or(1e3 * spec.lower, |ci| SMALL_NODE * ci);
    wanted.clamp(2.0 * spec.lower, 0.5 * spec.upper)
}

/// An embedded collapsed node's capacity as a share of the air's.
const SMALL_NODE: f64 = 0.01;

/// The optima that an optimum `theta` points to and random starts often miss:
/// the noise split the other way round ([`noise_swapped`]) and, for TiTmTe,
/// the masses' roles exchanged ([`mirror`]).
fn alternatives(model: &ZoneModel, theta: &[f64], ts: f64) -> Vec<Vec<f64>> {
    let mut out = vec![noise_swapped(model, theta, ts)];
    let exchanged: Vec<Vec<f64>> = mirror(model, theta)
        .into_iter()
        .chain(role_swaps(model, theta))
        .collect();
    let moved_in: Vec<Vec<f64>> = exchanged
        .iter()
        .map(|t| off_the_bounds(model, t.clone()))
        .filter(|t| !exchanged.contains(t))
        .collect();
    out.extend(exchanged);
    out.extend(moved_in);
    out
}

/// `theta` with every free parameter at a bound moved back in: a network
/// parameter to the middle of its start range, a noise intensity to the
/// least of its start range. At a bound the transform is flat and the
/// trust region cannot bring a parameter back: blg_1's TiTmTe, its masses
/// exchanged from the optimum with `Aw` at 1e-10 m2, stayed 1.03 below the
/// optimum of `Aw` 1.4 m2 that the exchange points to.
fn off_the_bounds(model: &ZoneModel, mut theta: Vec<f64>) -> Vec<f64> {
    let n_network = model.network.parameters().len();
    for (i, spec) in model.specs.iter().enumerate() {
        if spec.fixed.is_some() || !spec.at_bound(theta[i]) {
            continue;
        }
        if i < n_network {
            theta[i] = spec.from_free(spec.start_at(0.5));
        } else if spec.name.starts_with("sigma_") {
            theta[i] = spec.start_range.0;
        }
    }
    theta
}

/// The measured node's capacity exchanged with each other node's: the
/// likelihood's other optimum where the second node carries the mass and the
/// air follows it (TiTh on the N2 living room: `Ci` 2e6 and `Ch` 3e7 J/K
/// beside `Ci` 4e7 and `Ch` 6e5, 3.5 apart in lnL, the better of which eight
/// random starts found at some seeds only). Where the measured capacity is
/// held to fix the scale of a network without a known heat flow, the swapped
/// vector is rescaled back to it (every capacity, aperture and gain by `k`,
/// every resistance by `1/k`: the same model).
fn role_swaps(model: &ZoneModel, theta: &[f64]) -> Vec<Vec<f64>> {
    let names = model.names();
    let at = |n: &str| names.iter().position(|x| x == n);
    let net = &model.network;
    let Some(&measured) = net.measured().first() else {
        return Vec::new();
    };
    let Some(m) = at(net.capacity(measured)) else {
        return Vec::new();
    };
    let held = model.specs[m].fixed;
    let n_network = net.parameters().len();
    // Rescaling is the model's symmetry only without a known heat flow, and
    // would move any other held parameter.
    let rescalable = !net.has_known_heat_flow()
        && (0..n_network).all(|i| i == m || model.specs[i].fixed.is_none());
    if held.is_some() && !rescalable {
        return Vec::new();
    }
    (0..net.states().len())
        .filter(|&j| j != measured)
        .filter_map(|j| at(net.capacity(j)))
        .filter(|&c| model.specs[c].fixed.is_none())
        .map(|c| {
            let mut out = theta.to_vec();
            out.swap(m, c);
            if let Some(wanted) = held {
                let k = wanted / out[m];
                for (i, name) in names.iter().enumerate().take(n_network) {
                    match &name[..1] {
                        "R" => out[i] /= k,
                        "C" | "A" | "G" => out[i] *= k,
                        _ => {}
                    }
                }
                out[m] = wanted;
            }
            out
        })
        .collect()
}

/// The air's spread per sample moved into the measurement noise and the
/// measurement noise into the air's process noise: the likelihood often has
/// one optimum with each near zero.
fn noise_swapped(model: &ZoneModel, theta: &[f64], ts: f64) -> Vec<f64> {
    let names = model.names();
    let mut out = theta.to_vec();
    if let (Some(i), Some(y)) = (
        names.iter().position(|n| n == "sigma_Ti"),
        names.iter().position(|n| n == "sigma_y"),
    ) {
        out[i] = theta[y] / ts.sqrt();
        out[y] = theta[i] * ts.sqrt();
    }
    out
}

/// Two masses behind the air, an interior `Tm` and an envelope `Te` (TiTmTe),
/// trade places when the envelope barely reaches the ambient: both labellings
/// are optima, one often unreached by the random starts. The other one of
/// `theta`: `Cm` and `Ce`, `Rim` and `Rie`, their noises and initial states swapped.
fn mirror(model: &ZoneModel, theta: &[f64]) -> Option<Vec<f64>> {
    let names = model.names();
    let at = |n: &str| names.iter().position(|x| x == n);
    let pairs = [
        ("Cm", "Ce"),
        ("Rim", "Rie"),
        ("sigma_Tm", "sigma_Te"),
        ("x0_Tm", "x0_Te"),
    ];
    let mut out = theta.to_vec();
    for (a, b) in pairs {
        let (i, j) = (at(a)?, at(b)?);
        out.swap(i, j);
    }
    Some(out)
}

/// `big`'s parameter `name` at `value`, unless it is held fixed.
fn set(values: &mut [f64], big: &ZoneModel, name: &str, value: f64) {
    if let Some(i) = big.specs.iter().position(|s| s.name == name) {
        if big.specs[i].fixed.is_none() {
            values[i] = value;
        }
    }
}

/// The states `extra` at rest given the others' initial values and the first inputs:
/// `x_E = -A_EE^-1 (A_ES x_S + B_E u_0)`.
fn quasi_steady(model: &ZoneModel, theta: &[f64], data: &ZoneData, extra: &[&String]) -> Vec<f64> {
    let ss = model.state_space(theta);
    let states = model.network.states();
    let x0 = model.noise(theta).x0;
    let u0: Vec<f64> = model
        .network
        .inputs()
        .iter()
        .map(|n| {
            data.input(n)
                .and_then(|v| v.first().copied())
                .unwrap_or(0.0)
        })
        .collect();
    let e: Vec<usize> = extra
        .iter()
        .filter_map(|x| states.iter().position(|s| s == *x))
        .collect();
    // No extra state (a nesting by parameters, as TiTeThTsAe over TiTeThTs):
    // nothing to solve, and nalgebra's empty LU would underflow.
    if e.is_empty() {
        return Vec::new();
    }
    let others: Vec<usize> = (0..states.len()).filter(|i| !e.contains(i)).collect();
    let a_ee = DMatrix::from_fn(e.len(), e.len(), |i, j| ss.a[(e[i], e[j])]);
    let rhs = DVector::from_fn(e.len(), |i, _| {
        let coupling: f64 = others.iter().map(|&j| ss.a[(e[i], j)] * x0[j]).sum();
        let inputs: f64 = (0..u0.len()).map(|k| ss.b[(e[i], k)] * u0[k]).sum();
        -(coupling + inputs)
    });
    match a_ee.lu().solve(&rhs) {
        Some(x) if x.iter().all(|v| v.is_finite()) => x.iter().copied().collect(),
        _ => e.iter().map(|&i| x0[i]).collect(),
    }
}

/// Fit every model of one zone in nesting order (those that nest none first,
/// those of one depth in parallel), each warm-started from the optimum of every
/// fitted structure it nests, and enforce `ln L(big) >= ln L(nested) -`
/// [`TOLERANCE`]: a structure that falls short gets up to [`EXTRA_ROUNDS`]
/// rounds of fresh starts, then [`Flag::BelowNested`]. The results come in
/// the order of `models`.
pub fn fit_nested(
    models: &[ZoneModel],
    data: &ZoneData,
    settings: &Settings,
) -> Vec<Result<Estimate, DataError>> {
    let mut results: Vec<Option<Result<Estimate, DataError>>> = vec![None; models.len()];
    let depth = depths(models);
    for d in 0..=depth.iter().copied().max().unwrap_or(0) {
        let level: Vec<usize> = (0..models.len()).filter(|&i| depth[i] == d).collect();
        let fitted: Vec<(usize, Result<Estimate, DataError>)> = level
            .par_iter()
            .map(|&i| (i, fit_one(models, &results, i, data, settings)))
            .collect();
        for (i, r) in fitted {
            results[i] = Some(r);
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every level fitted"))
        .collect()
}

/// Each model's place in the nesting order: 0 for one that nests none of the
/// others, else one more than the deepest it nests.
fn depths(models: &[ZoneModel]) -> Vec<usize> {
    let mut depth = vec![0; models.len()];
    // Nesting is a strict order: as many passes as models settle it.
    for _ in 0..models.len() {
        for i in 0..models.len() {
            depth[i] = (0..models.len())
                .filter(|&j| nests(&models[i], &models[j]))
                .map(|j| depth[j] + 1)
                .max()
                .unwrap_or(0);
        }
    }
    depth
}

/// The nested structures already fitted: `(index, estimate)`.
fn nested<'a>(
    models: &[ZoneModel],
    results: &'a [Option<Result<Estimate, DataError>>],
    i: usize,
) -> Vec<(usize, &'a Estimate)> {
    (0..models.len())
        .filter(|&j| nests(&models[i], &models[j]))
        .filter_map(|j| match &results[j] {
            Some(Ok(e)) => Some((j, e)),
            _ => None,
        })
        .collect()
}

fn fit_one(
    models: &[ZoneModel],
    results: &[Option<Result<Estimate, DataError>>],
    i: usize,
    data: &ZoneData,
    settings: &Settings,
) -> Result<Estimate, DataError> {
    let model = &models[i];
    let below = nested(models, results, i);
    let warm: Vec<Vec<f64>> = below
        .iter()
        .map(|(j, e)| embed(&models[*j], &e.theta, model, data))
        .collect();
    let clock = std::time::Instant::now();
    // The Latin-hypercube starts race the best nested optimum, which a warm
    // start holds; those of the later searches the best found so far.
    let nested_best = below.iter().map(|(_, e)| e.log_likelihood).reduce(f64::max);
    let mut found = search(model, data, settings, &warm, nested_best)?;
    let reach = |found: &Search| {
        Some(nested_best.map_or(found.log_likelihood, |n| n.max(found.log_likelihood)))
    };
    let only_these = Settings {
        starts: 0,
        ..settings.clone()
    };
    // The alternatives of each new best, until they lead nowhere better: on
    // blg_1's TiTmTe the first best (lnL -1422.6 at some seeds) pointed to
    // -1391.8, whose exchanged masses point to the optimum, -1390.7.
    for _ in 0..ALTERNATIVE_ROUNDS {
        let before = found.log_likelihood;
        let other = alternatives(model, &found.theta(model, data)?, data.ts);
        found.merge(search(model, data, &only_these, &other, reach(&found))?);
        if found.log_likelihood <= before + TOLERANCE {
            break;
        }
    }
    let worst_deficit = |ll: f64| {
        below
            .iter()
            .map(|(_, n)| n.log_likelihood - ll)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    for round in 1..=EXTRA_ROUNDS {
        if worst_deficit(found.log_likelihood) <= TOLERANCE {
            break;
        }
        let more = settings
            .clone()
            .seed(settings.seed.wrapping_add(round * 7919));
        let again = search(
            model,
            data,
            &more,
            &[found.theta(model, data)?],
            reach(&found),
        )?;
        found.merge(again);
    }
    let bound_costs = noise_bound_costs(model, data, settings, &found)?;
    let mut best = conclude(model, data, settings, found, clock);
    best.flags.extend(bound_costs);
    for (j, e) in &below {
        let deficit = e.log_likelihood - best.log_likelihood;
        if deficit > TOLERANCE {
            best.flags.push(Flag::BelowNested {
                nested: models[*j].structure.clone(),
                deficit,
            });
        }
    }
    best.seconds = clock.elapsed().as_secs_f64();
    Ok(best)
}

/// How much `ln L` each noise intensity at its upper bound costs: the
/// search's best refitted with that bound [`WIDER`] times wider, one warm
/// start. The flags say so (the bounds stay: the ridge a heater node's noise
/// runs along has no finite optimum to widen them to).
fn noise_bound_costs(
    model: &ZoneModel,
    data: &ZoneData,
    settings: &Settings,
    found: &Search,
) -> Result<Vec<Flag>, DataError> {
    let theta = found.theta(model, data)?;
    let mut flags = Vec::new();
    for (i, spec) in model.specs.iter().enumerate() {
        let noise = spec.name.starts_with("sigma_");
        if !noise || spec.fixed.is_some() || !at_upper(spec, theta[i]) {
            continue;
        }
        let mut wide = model.clone();
        wide.specs[i].upper *= WIDER;
        let only_warm = Settings {
            starts: 0,
            ..settings.clone()
        };
        let refit = search(&wide, data, &only_warm, std::slice::from_ref(&theta), None)?;
        flags.push(Flag::NoiseAtUpperBound {
            parameter: spec.name.clone(),
            upper: spec.upper,
            cost: (refit.log_likelihood - found.log_likelihood).max(0.0),
        });
    }
    Ok(flags)
}

/// How many times wider a noise bound is for [`noise_bound_costs`]' refit.
const WIDER: f64 = 100.0;

/// Whether `value` is within the at-bound share of `spec`'s upper bound.
fn at_upper(spec: &crate::params::ParamSpec, value: f64) -> bool {
    let mid = 0.5 * (spec.lower + spec.upper);
    value > mid && spec.at_bound(value)
}

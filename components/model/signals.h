#pragma once
/// The signals the observers and the controller exchange, as plain fixed-size values (the DDS
/// processes convert their IDL samples to and from these; the math never sees DDS types).

#include "model/model.h"

namespace exo {

/// What an observer gets at sample k.
struct ObserverInput {
  Vec2 measured_angles_rad{Vec2::Zero()};  ///< y_k = (y1, y3)
  Vec2 applied_torque_Nm{Vec2::Zero()};    ///< u held over [t_{k−1}, t_k] (ignored at k = 0)
};

/// An observer's output at sample k: the estimate the controller uses at t_k.
struct StateEstimate {
  Vec4 x_hat{Vec4::Zero()};     ///< (x̂1, x̂2, x̂3, x̂4), rad and rad/s
  Vec2 d_hat{Vec2::Zero()};     ///< estimated total disturbance, N·m
  Vec2 zeta_hat{Vec2::Zero()};  ///< ζ̂ = M⁻¹·d̂, rad/s² (ASTSMO's unknown input)
  Vec2 z_hat{Vec2::Zero()};     ///< ASTSMO velocity states (z2, z4), rad/s; the EKF's x̂2, x̂4
};

}  // namespace exo

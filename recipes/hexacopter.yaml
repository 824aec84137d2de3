# Example (not part of the quickstart): identify the hexacopter with a manipulator arm from its
# real flights in ../shared/data (not shipped with quadsyn: run only where that folder exists).
# Its .mat files have their own layout, named per log with variables:; the measured signals are
# one sample longer than the commands and are cut to them (with a warning). Its lag is about
# 1 s on the forward/lateral axes, so the delay search reaches 2 s.
name: hexacopter
identify:
  logs:
    - path: ../../shared/data/hexacopter/Datos_Prueba9.mat
      variables: &hexa {dt: dt_loop, x: xu, y: yu, z: zu, psi: psi,
                        u_l: vf, u_m: vl, u_n: ve, omega: w,
                        u_l_ref: vf_ref, u_m_ref: vl_ref, u_n_ref: ve_ref, omega_ref: w_ref}
  validation_logs:
    - {path: ../../shared/data/hexacopter/Datos_Prueba1.mat, variables: *hexa}
  structure: diagonal
  delay: auto
  delay_max_s: 2.0

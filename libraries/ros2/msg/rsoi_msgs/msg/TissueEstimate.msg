# Output of an online tissue estimator (rsoi.msg.TissueEstimate/1).
std_msgs/Header header
# hunt_crossley, kelvin_voigt, ...
string model
# SI names, e.g. k, b, n, a0
string[] parameter_names
float64[] parameters
# N/m (or the model's SI unit)
float64 stiffness
# K = k x_c^n (N)
float64 stiffness_index
bool converged
# |f - f_hat| (N)
float64 residual
bool in_contact
# palpated point (m)
geometry_msgs/Point contact_location

"""Between the upper and the lower controller: command authority, takeover requests and AEB.

Not in the paper. The paper presets keep the paper's limits inside its controllers (Eq. 20 as
soft constraints of the MPC): their authority profile ``paper`` passes the demand on unchanged
and only counts it against Eq. 20's bounds. The ``production`` profile applies ISO 15622-style
limits; the AEB layer (staged by enhanced TTC and required deceleration) is an option of its
own.
"""

from acc_sumo.safety.aeb import (
    AebInput,
    AebParams,
    AebStage,
    EmergencyBraking,
    enhanced_ttc_s,
    required_decel_mps2,
)
from acc_sumo.safety.authority import AUTHORITY_PROFILES, Authority, AuthorityParams
from acc_sumo.safety.layer import SafetyLayer

__all__ = [
    "AUTHORITY_PROFILES",
    "AebInput",
    "AebParams",
    "AebStage",
    "Authority",
    "AuthorityParams",
    "EmergencyBraking",
    "SafetyLayer",
    "enhanced_ttc_s",
    "required_decel_mps2",
]

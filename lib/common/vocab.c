/* vocab.c - the skeleton vocabulary of flag VOCAB (vocab.h, SPEC.md Appendix B). */
#include "vocab.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* SPEC.md Appendix B, item 3, in its order. */
static const char NAMES[] =
    "Hips Spine Spine1 Spine2 Spine3 Chest UpperChest Neck Neck1 Head HeadTop_End HeadEnd "
    "LeftShoulder LeftArm LeftForeArm LeftHand LeftUpLeg LeftLeg LeftFoot LeftToeBase LeftToe_End "
    "RightShoulder RightArm RightForeArm RightHand RightUpLeg RightLeg RightFoot RightToeBase "
    "RightToe_End LeftHandThumb1 LeftHandThumb2 LeftHandThumb3 LeftHandIndex1 LeftHandIndex2 "
    "LeftHandIndex3 LeftHandMiddle1 LeftHandMiddle2 LeftHandMiddle3 LeftHandRing1 LeftHandRing2 "
    "LeftHandRing3 LeftHandPinky1 LeftHandPinky2 LeftHandPinky3 RightHandThumb1 RightHandThumb2 "
    "RightHandThumb3 RightHandIndex1 RightHandIndex2 RightHandIndex3 RightHandMiddle1 "
    "RightHandMiddle2 RightHandMiddle3 RightHandRing1 RightHandRing2 RightHandRing3 "
    "RightHandPinky1 RightHandPinky2 RightHandPinky3 LHipJoint RHipJoint LowerBack LeftFingerBase "
    "RightFingerBase LThumb RThumb hip abdomen chest neck head leftEye rightEye lCollar lShldr "
    "lForeArm lHand rCollar rShldr rForeArm rHand lButtock lThigh lShin lFoot rButtock rThigh "
    "rShin rFoot lThumb1 lThumb2 lThumb3 lIndex1 lIndex2 lIndex3 lMid1 lMid2 lMid3 lRing1 lRing2 "
    "lRing3 lPinky1 lPinky2 lPinky3 rThumb1 rThumb2 rThumb3 rIndex1 rIndex2 rIndex3 rMid1 rMid2 "
    "rMid3 rRing1 rRing2 rRing3 rPinky1 rPinky2 rPinky3 pelvis spine_01 spine_02 spine_03 neck_01 "
    "head clavicle_l upperarm_l lowerarm_l hand_l thigh_l calf_l foot_l ball_l clavicle_r "
    "upperarm_r lowerarm_r hand_r thigh_r calf_r foot_r ball_r Root joint_Root Pelvis Waist "
    "UpperLeg_L LowerLeg_L Foot_L Toes_L Shoulder_L UpperArm_L LowerArm_L Hand_L UpperLeg_R "
    "LowerLeg_R Foot_R Toes_R Shoulder_R UpperArm_R LowerArm_R Hand_R SpineBase SpineMid "
    "SpineShoulder ShoulderLeft ElbowLeft WristLeft HandLeft HipLeft KneeLeft AnkleLeft FootLeft "
    "ShoulderRight ElbowRight WristRight HandRight HipRight KneeRight AnkleRight FootRight "
    "LeftHip LeftKnee LeftAnkle LeftToe LeftCollar LeftElbow LeftWrist RightHip RightKnee "
    "RightAnkle RightToe RightCollar RightElbow RightWrist Bip01 Bip01_Pelvis Bip01_Spine "
    "Bip01_Spine1 Bip01_Neck Bip01_Head Bip01_L_Thigh Bip01_L_Calf Bip01_L_Foot Bip01_L_Toe0 "
    "Bip01_L_Clavicle Bip01_L_UpperArm Bip01_L_Forearm Bip01_L_Hand Bip01_R_Thigh Bip01_R_Calf "
    "Bip01_R_Foot Bip01_R_Toe0 Bip01_R_Clavicle Bip01_R_UpperArm Bip01_R_Forearm Bip01_R_Hand "
    "CC_Base_BoneRoot CC_Base_Hip CC_Base_Pelvis CC_Base_Waist CC_Base_Spine01 CC_Base_Spine02 "
    "CC_Base_NeckTwist01 CC_Base_NeckTwist02 CC_Base_Head CC_Base_L_Thigh CC_Base_L_Calf "
    "CC_Base_L_Foot CC_Base_L_ToeBase CC_Base_L_Clavicle CC_Base_L_Upperarm CC_Base_L_Forearm "
    "CC_Base_L_Hand CC_Base_R_Thigh CC_Base_R_Calf CC_Base_R_Foot CC_Base_R_ToeBase "
    "CC_Base_R_Clavicle CC_Base_R_Upperarm CC_Base_R_Forearm CC_Base_R_Hand mixamorig:Hips "
    "mixamorig:Spine mixamorig:LeftUpLeg mixamorig:RightUpLeg";

static const char *const TEMPLATE_LINES[] = {
    /* 0: at I, 1: at J, 2: at J + U */
    "0JOINT ",
    "0{",
    "1OFFSET 0.000000 0.000000 0.000000",
    "1CHANNELS 3 Zrotation Xrotation Yrotation",
    "1CHANNELS 3 Zrotation Yrotation Xrotation",
    "1CHANNELS 3 Xrotation Yrotation Zrotation",
    "1CHANNELS 3 Yrotation Xrotation Zrotation",
    "1CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
    "1End Site",
    "1{",
    "2OFFSET 0.000000 0.000000 0.000000",
    "1}",
    "0}",
};

/* Appends s (n bytes) at *o unless that passes end (then *o stops at end). */
static void put(char **o, const char *end, const char *s, size_t n)
{
    if ((size_t)(end - *o) < n) {
        *o = (char *)end;
        return;
    }
    memcpy(*o, s, n);
    *o += n;
}

static void line(char **o, const char *end, const char *unit, int indents, const char *text)
{
    for (int k = 0; k < indents; k++) put(o, end, unit, strlen(unit));
    put(o, end, text, strlen(text));
    put(o, end, "\n", 1);
}

/* V into dst (cap bytes); its length, or cap if it did not fit. */
static size_t build(char *dst, size_t cap)
{
    static const char *const UNITS[3] = {"    ", "  ", "\t"};
    static const char *const HEAD[] = {"HIERARCHY", "ROOT Hips", "{", "\tOFFSET 0.000000 0.000000 0.000000",
                                       "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"};
    static const char *const TAIL[] = {"}", "MOTION", "Frames: 0", "Frame Time: 0.0083333"};
    char *o = dst, *end = dst + cap;
    for (int u = 0; u < 3; u++)
        for (int d = 8; d >= 0; d--)
            for (size_t l = 0; l < sizeof TEMPLATE_LINES / sizeof *TEMPLATE_LINES; l++)
                line(&o, end, UNITS[u], d + (TEMPLATE_LINES[l][0] - '0'), TEMPLATE_LINES[l] + 1);
    for (size_t l = 0; l < sizeof HEAD / sizeof *HEAD; l++) line(&o, end, "", 0, HEAD[l]);
    for (const char *p = NAMES; *p;) {
        size_t len = strcspn(p, " ");
        put(&o, end, "JOINT ", 6);
        put(&o, end, p, len);
        put(&o, end, "\n", 1);
        p += len + (p[len] == ' ');
    }
    for (size_t l = 0; l < sizeof TAIL / sizeof *TAIL; l++) line(&o, end, "", 0, TAIL[l]);
    return (size_t)(o - dst);
}

#define VOCAB_CAP 32768 /* V is 17132 bytes */
/* Built under the lock on first use; a failed allocation is tried again by the next call. */
static char *vocab;
static size_t vocab_len;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

static void init(void)
{
    char *v = malloc(VOCAB_CAP);
    if (!v) return;
    size_t n = build(v, VOCAB_CAP);
    if (n == VOCAB_CAP) { /* never: the cap is known to hold it */
        free(v);
        return;
    }
    vocab_len = n;
    vocab = v;
}

const unsigned char *sisri_vocab(size_t *len)
{
    pthread_mutex_lock(&lock);
    if (!vocab) init();
    const char *v = vocab;
    *len = v ? vocab_len : 0;
    pthread_mutex_unlock(&lock);
    return (const unsigned char *)v;
}

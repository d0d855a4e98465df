# ByteBank: log in with a PIN, see accounts, send a transfer through a form.
name: banking
title: ByteBank
device_class: phone
icon: bank
state: {pin: "", authed: false, iban: "", amount: "", note: "", sent: 0, savings: false, alerts: false, confirmed: false}
start: login
screens:
  - id: login
    title: ByteBank
    enter_lines: 5
    widgets:
      - {id: support, kind: icon, icon: bell, box: [316, 54, 404, 100], action: {lines: 2, goto: support}}
      - {id: logo, kind: image, icon: bank, height: 260}
      - {id: pin_label, kind: text, text: Enter your PIN}
      - {id: pin, kind: input, text: PIN, bind: pin, secret: true, sample: "1234"}
      - id: unlock
        kind: button
        text: Unlock
        action: {lines: 5, guard: "pin == \"1234\"", set: {authed: true}, goto: accounts, replace: true,
                 then_lines: 3, else: {lines: 3, set: {pin: "\"\""}}}
  - id: accounts
    title: Accounts
    enter_lines: 9
    widgets:
      - {id: balance, kind: text, text: "Balance 2,450.00"}
      - {id: transfer_btn, kind: button, text: New transfer, action: {lines: 2, goto: transfer}}
      - {id: settings_btn, kind: button, text: Settings, action: {lines: 2, goto: settings}}
      - id: acc_list
        kind: list
        rows:
          - {text: Current account, subtitle: "1,200.00", icon: bank}
          - {text: Savings, subtitle: "1,250.00", icon: coin}
          - {text: Credit card, subtitle: "-120.00", icon: lock}
          - {text: Travel fund, subtitle: "300.00", icon: coin}
        row_action: {handler: accounts.open, lines: 3, guard: "item == 1", goto: history, then_lines: 2, else: {lines: 2, goto: history}}
  - id: history
    title: History
    back_button: true
    enter_lines: 4
    widgets:
      - id: tx_list
        kind: list
        rows: ["Coffee -3.20", "Salary +2100", "Rent -900", "Groceries -54", "Cinema -12", "Refund +20", "Gym -30",
               "Books -18", "Taxi -15", "Gift +50"]
      - {id: hist_note, kind: text, text: "Last 30 days", box: [32, 1380, 688, 1440]}
  - id: transfer
    title: Transfer
    back_button: true
    enter_lines: 7
    widgets:
      - {id: iban_label, kind: text, text: Recipient IBAN}
      - {id: iban, kind: input, text: IBAN, bind: iban, sample: "de12345"}
      - {id: amount_label, kind: text, text: Amount}
      - {id: amount, kind: input, text: Amount, bind: amount, sample: "50"}
      - {id: note, kind: input, text: Reference, bind: note, sample: "rent"}
      - {id: from_savings, kind: checkbox, text: Pay from savings, bind: savings}
      - id: review
        kind: button
        text: Review
        action: {lines: 6, guard: "iban != \"\" and amount != \"\"", goto: confirm, then_lines: 3, else: {lines: 3}}
  - id: confirm
    title: Send money?
    modal: true
    enter_lines: 3
    widgets:
      - {id: c_text, kind: text, text: "Send {amount} to {iban}"}
      - id: c_send
        kind: button
        text: Send
        action: {lines: 5, set: {sent: "sent + 1", confirmed: true, iban: "\"\"", amount: "\"\""}, goto: receipt, replace: true, then_lines: 2}
      - {id: c_cancel, kind: button, text: Cancel, action: {lines: 1, back: true}}
  - id: receipt
    title: Sent
    enter_lines: 4
    widgets:
      - {id: r_img, kind: image, icon: check, height: 240}
      - {id: r_text, kind: text, text: "Transfer {sent} sent"}
      - {id: r_done, kind: button, text: Done, action: {lines: 2, goto: accounts, replace: true}}
  - id: settings
    title: Settings
    back_button: true
    enter_lines: 4
    widgets:
      - {id: alerts, kind: switch, text: Payment alerts, bind: alerts, action: {lines: 2, guard: "alerts", then_lines: 1, else: {lines: 1}}}
      - {id: lock, kind: button, text: Lock app, action: {lines: 3, set: {authed: false, pin: "\"\""}, goto: login, replace: true}}
  - id: support
    title: Support
    back_button: true
    enter_lines: 3
    widgets:
      - {id: hotline, kind: text, text: "Call 0800 123 456"}
      - {id: faq, kind: list, rows: [Lost card, Change PIN, Limits, Fees, Open account], row_action: {handler: support.faq, lines: 2}}
crashes:
  - {id: crash_savings_transfer, screen: transfer, widget: review, when: "savings and iban != \"\" and amount != \"\""}
  - {id: crash_alerts_sent, screen: settings, widget: alerts, when: "value and sent > 0"}
